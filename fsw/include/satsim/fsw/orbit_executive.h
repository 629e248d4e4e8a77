// On-board execution of paper 002's orbit corrections (issue 7): the time-tagged telecommand queue
// (telecommands.h) and what its commands do on a spacecraft with four thrusters (+Y, -Y, +Z, -Z body
// axes) and an attitude it is told (the plant's ideal-attitude option, docs/plant.md). No DDS: the
// orbit_fsw node feeds it the received frames and the GNSS fix of each step, and writes what it returns.
//
//   BURN_ATTITUDE [axis]      the correction attitude of ground/sun_arcs.h: body X at the Earth's centre,
//                             the coded axis along the transversal +t, re-aimed from the fix every aim_step;
//   THRUSTER_ON [d, sign]     the thruster along sign x (the axis) fires for d seconds (the device closes it
//                             by itself then); refused at execution without a burn attitude;
//   THRUSTER_OFF              closes it (a no-op when the burn has ended by itself);
//   SET_ATTITUDE [q, slew]    holds the inertial attitude q (the ideal plant takes it at once: slew unused);
//   SET_MODE [0]              standby: the thruster closed, the attitude held; other modes are not this
//                             FSW's (executed = false with the reason);
//   NOOP                      executed, nothing else; DEVICE_FAILURE: not handled here (executed = false).
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "satsim/fsw/telecommands.h"

namespace satsim::fsw {

// The correction attitude q_NB for an axis code (1 = +Y, 2 = -Y, 3 = +Z, 4 = -Z along +t) from the
// orbit state in N: X = -r/|r|, the coded axis along t = (r x v) x r / |...|, the third axis making a
// right-handed triad (+Y: Z = -n; -Y: Z = +n; +Z: Y = +n; -Z: Y = -n, n the orbit normal).
Eigen::Quaterniond BurnAttitudeNB(int axis, const Eigen::Vector3d& p_NB_N, const Eigen::Vector3d& v_NB_N);
// The thruster of the set [+Y, -Y, +Z, -Z] (indices 0..3) that thrusts along sign x (the coded axis).
int BurnThruster(int axis, int sign);

enum class OrbitMode { kStandby, kAttitudeHold, kBurnAttitude, kBurning };
const char* OrbitModeName(OrbitMode m);

struct ExecutiveConfig {
  TelecommandQueue::Limits limits;
  double aim_step = 60;   // [s] the burn attitude is re-aimed from the fix this often
};

// One line of the downlinked TelecommandAck stream.
struct TcReport {
  uint32_t sequence_number = 0;
  bool accepted = false;
  bool executed = false;
  std::string reason;     // NACK reason, or why an accepted command could not be executed
};

struct ValveCommand {
  int thruster = 0;
  bool fire = false;
  double duration = 0;    // [s] fire: closes by itself after this long
};

class OrbitExecutive {
 public:
  static constexpr int64_t kNone = std::numeric_limits<int64_t>::max();
  explicit OrbitExecutive(const ExecutiveConfig& config = {});

  // A received frame: validated and queued (telecommands.h); the report is its ACK or NACK.
  TcReport Receive(const TcFrame& frame, int64_t now_ns);

  struct Actions {
    std::vector<TcReport> reports;       // executions (executed true, or false with the reason)
    std::vector<ValveCommand> valves;
    bool attitude = false;               // a new attitude command
    Eigen::Quaterniond q_NB = Eigen::Quaterniond::Identity();
  };
  // At now: executes the commands due, ends a burn whose duration is over, and re-aims the burn attitude
  // from the fix (p, v in N at now) when due. Without a valid fix the attitude is not re-aimed.
  Actions Step(int64_t now_ns, const Eigen::Vector3d& p_NB_N, const Eigen::Vector3d& v_NB_N, bool fix_valid);
  // The next time it must run (kNone: nothing to do until a frame arrives).
  int64_t NextWake() const;

  OrbitMode mode() const { return mode_; }
  int axis() const { return axis_; }
  const TelecommandQueue& queue() const { return queue_; }
  uint64_t executed() const { return executed_; }
  uint64_t execution_failures() const { return execution_failures_; }
  uint64_t burns() const { return burns_; }
  double commanded_burn_time() const { return burn_time_; }   // [s] sum of the THRUSTER_ON durations executed

 private:
  TcReport Execute(const TcFrame& f, int64_t now_ns, Actions& out);
  void CloseValve(Actions& out);

  ExecutiveConfig config_;
  TelecommandQueue queue_;
  OrbitMode mode_ = OrbitMode::kStandby;
  int axis_ = 0;
  int open_thruster_ = -1;
  int64_t burn_end_ns_ = kNone;
  int64_t next_aim_ns_ = kNone;
  uint64_t executed_ = 0, execution_failures_ = 0, burns_ = 0;
  double burn_time_ = 0;
};

}  // namespace satsim::fsw
