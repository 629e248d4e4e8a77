#include "satsim/fsw/orbit_executive.h"

#include <cmath>
#include <cstdio>

namespace satsim::fsw {

using Eigen::Vector3d;

Eigen::Quaterniond BurnAttitudeNB(int axis, const Vector3d& p_NB_N, const Vector3d& v_NB_N) {
  const Vector3d r = p_NB_N.normalized();
  const Vector3d n = p_NB_N.cross(v_NB_N).normalized();
  const Vector3d t = n.cross(r);
  Eigen::Matrix3d R;   // columns: body X, Y, Z in N
  R.col(0) = -r;
  switch (axis) {
    case 1: R.col(1) = t; R.col(2) = -n; break;
    case 2: R.col(1) = -t; R.col(2) = n; break;
    case 3: R.col(2) = t; R.col(1) = n; break;
    case 4: R.col(2) = -t; R.col(1) = -n; break;
    default: return Eigen::Quaterniond::Identity();
  }
  return Eigen::Quaterniond(R).normalized();
}

int BurnThruster(int axis, int sign) {
  // +Y axis along +t: thrust along +t needs the +Y thruster (0), against it the -Y one (1); and so on.
  const bool y = axis == 1 || axis == 2;
  const bool axis_positive = axis == 1 || axis == 3;
  const bool along_positive = axis_positive == (sign > 0);
  return (y ? 0 : 2) + (along_positive ? 0 : 1);
}

const char* OrbitModeName(OrbitMode m) {
  switch (m) {
    case OrbitMode::kStandby: return "standby";
    case OrbitMode::kAttitudeHold: return "attitude_hold";
    case OrbitMode::kBurnAttitude: return "burn_attitude";
    case OrbitMode::kBurning: return "burning";
  }
  return "unknown";
}

OrbitExecutive::OrbitExecutive(const ExecutiveConfig& config) : config_(config), queue_(config.limits) {}

TcReport OrbitExecutive::Receive(const TcFrame& frame, int64_t now_ns) {
  const TcVerdict v = queue_.Submit(frame, now_ns);
  return {frame.sequence_number, v.accepted, false, v.reason};
}

void OrbitExecutive::CloseValve(Actions& out) {
  if (open_thruster_ >= 0) out.valves.push_back({open_thruster_, false, 0});
  open_thruster_ = -1;
  burn_end_ns_ = kNone;
}

TcReport OrbitExecutive::Execute(const TcFrame& f, int64_t now_ns, Actions& out) {
  TcReport r{f.sequence_number, true, true, ""};
  switch (static_cast<TcCommand>(f.command)) {
    case TcCommand::kNoop: break;
    case TcCommand::kSetMode:
      if (f.args[0] != 0) {
        r.executed = false;
        r.reason = "mode " + std::to_string(static_cast<int>(f.args[0])) +
                   " is not run by the orbit FSW (SET_MODE 0 = standby; burns by BURN_ATTITUDE and THRUSTER_ON)";
        break;
      }
      CloseValve(out);
      mode_ = OrbitMode::kStandby;
      next_aim_ns_ = kNone;
      break;
    case TcCommand::kSetAttitude:
      CloseValve(out);
      mode_ = OrbitMode::kAttitudeHold;
      next_aim_ns_ = kNone;
      out.attitude = true;
      out.q_NB = Eigen::Quaterniond(f.args[0], f.args[1], f.args[2], f.args[3]).normalized();
      break;
    case TcCommand::kBurnAttitude:
      if (open_thruster_ >= 0) {
        r.executed = false;
        r.reason = "a burn is in progress: BURN_ATTITUDE refused until THRUSTER_OFF";
        break;
      }
      axis_ = static_cast<int>(f.args[0]);
      mode_ = OrbitMode::kBurnAttitude;
      next_aim_ns_ = now_ns;   // aimed below, at this step
      break;
    case TcCommand::kThrusterOn: {
      if (mode_ != OrbitMode::kBurnAttitude && mode_ != OrbitMode::kBurning) {
        r.executed = false;
        r.reason = std::string("no burn attitude (mode ") + OrbitModeName(mode_) + "): THRUSTER_ON needs BURN_ATTITUDE first";
        break;
      }
      const double duration = f.args[0];
      const int thruster = BurnThruster(axis_, f.args[1] > 0 ? 1 : -1);
      if (open_thruster_ >= 0 && open_thruster_ != thruster) CloseValve(out);
      open_thruster_ = thruster;
      out.valves.push_back({thruster, true, duration});
      burn_end_ns_ = now_ns + static_cast<int64_t>(std::llround(duration * 1e9));
      mode_ = OrbitMode::kBurning;
      next_aim_ns_ = now_ns;   // the aim grid restarts at the burn's start
      ++burns_;
      burn_time_ += duration;
      break;
    }
    case TcCommand::kThrusterOff:
      CloseValve(out);
      if (mode_ == OrbitMode::kBurning || mode_ == OrbitMode::kBurnAttitude) mode_ = OrbitMode::kStandby;
      next_aim_ns_ = kNone;
      break;
    case TcCommand::kDeviceFailure:
      r.executed = false;
      r.reason = "DEVICE_FAILURE is not handled by the orbit FSW";
      break;
  }
  return r;
}

OrbitExecutive::Actions OrbitExecutive::Step(int64_t now_ns, const Vector3d& p_NB_N, const Vector3d& v_NB_N,
                                             bool fix_valid) {
  Actions out;
  // A burn whose duration is over: the device has closed the valve by itself.
  if (burn_end_ns_ != kNone && now_ns >= burn_end_ns_) {
    open_thruster_ = -1;
    burn_end_ns_ = kNone;
    mode_ = OrbitMode::kStandby;
    next_aim_ns_ = kNone;
  }
  for (const TcFrame& f : queue_.TakeDue(now_ns)) {
    TcReport r = Execute(f, now_ns, out);
    if (r.executed) {
      ++executed_;
    } else {
      ++execution_failures_;
    }
    out.reports.push_back(std::move(r));
  }
  if ((mode_ == OrbitMode::kBurnAttitude || mode_ == OrbitMode::kBurning) && next_aim_ns_ != kNone &&
      now_ns >= next_aim_ns_) {
    if (fix_valid) {
      out.attitude = true;
      out.q_NB = BurnAttitudeNB(axis_, p_NB_N, v_NB_N);
    }
    next_aim_ns_ = now_ns + static_cast<int64_t>(std::llround(config_.aim_step * 1e9));
  }
  return out;
}

int64_t OrbitExecutive::NextWake() const {
  int64_t next = std::min<int64_t>(queue_.next_exec_ns(), kNone);
  next = std::min(next, burn_end_ns_);
  next = std::min(next, next_aim_ns_);
  return next;
}

}  // namespace satsim::fsw
