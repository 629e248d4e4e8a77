#include "satsim/fsw/safe_mode.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "satsim/astro/constants.h"
#include "satsim/astro/frames.h"
#include "satsim/astro/shadow.h"
#include "satsim/astro/ephemeris.h"

namespace satsim::fsw {

namespace {
Eigen::Matrix3d PanelInertia(const Eigen::Vector3d& Jp, double g) {
  const double c = std::cos(g), s = std::sin(g), Jd = Jp.x() - Jp.y();
  Eigen::Matrix3d J;
  J << Jp.x() * c * c + Jp.y() * s * s, Jd * c * s, 0, Jd * c * s, Jp.x() * s * s + Jp.y() * c * c, 0, 0, 0, Jp.z();
  return J;
}
int64_t ToNs(double t) { return static_cast<int64_t>(std::llround(t * 1e9)); }
}  // namespace

SafeMode::SafeMode(const SafeModeConfig& config)
    : c_(config), epoch_(astro::Epoch::FromIsoUtc(config.epoch_utc)), law_(DesignDigitalLaw(config.T_u, config.prototype)) {
  if (!(c_.T_u > 0 && c_.m_max > 0)) throw std::invalid_argument("safe mode: T_u and m_max must be > 0");
  if (c_.magnetometer_filter_samples < 1) throw std::invalid_argument("safe mode: magnetometer_filter_samples >= 1");
}

Eigen::Matrix3d SafeMode::Inertia(double gamma) const {
  return c_.J_parked + 2.0 * (PanelInertia(c_.panel_J, gamma) - PanelInertia(c_.panel_J, 0.0));
}

void SafeMode::Navigate(const SafeModeTick& tick) {
  if (tick.gnss_valid) {
    const double gmst = epoch_.Gmst(ToNs(tick.t));
    const Quat q_NE = astro::EarthFixedAttitude(gmst);
    const auto pv = astro::EarthFixedToInertial(gmst, tick.p_EB_E, tick.v_EB_E);
    const Eigen::Vector3d& p_N = pv.p_NB_N;
    const Eigen::Vector3d& v_N = pv.v_NB_N;
    // An ascending node: z changes sign upward. A crossing within a tenth of an orbit of the start or of
    // the last counted node is the same node seen again (noise at the start) and is not counted.
    const double period = 2 * M_PI * std::sqrt(std::pow(p_N.norm(), 3) / constants::kEgm96_Mu);
    const bool crossed = have_nav_ && p_N_.z() < 0 && p_N.z() >= 0 && v_N.z() > 0 &&
                         tick.t - last_node_t_ > 0.1 * period;
    if (crossed) last_node_t_ = tick.t;
    p_N_ = p_N;
    v_N_ = v_N;
    q_NB_ = (q_NE * tick.q_EB).normalized();
    t_nav_ = tick.t;
    have_nav_ = true;
    if (crossed) OnAscendingNode(tick.t);
    q_history_.emplace_back(tick.t, q_NB_);
    while (q_history_.size() > 1 && tick.t - q_history_[1].first >= c_.rate_window_s - 1e-6) q_history_.pop_front();
    const double span = tick.t - q_history_.front().first;
    status_.rate_valid = span >= c_.rate_window_s - 0.5;
    if (span > 0) status_.w_est_B = RateFromQuaternions(q_history_.front().second, q_NB_, span);
  }
  if (tick.mag_valid) {
    b_window_.push_back(tick.b_meas_B);
    while (static_cast<int>(b_window_.size()) > c_.magnetometer_filter_samples) b_window_.pop_front();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& b : b_window_) sum += b;
    status_.b_est_B = sum / static_cast<double>(b_window_.size());
  }
}

bool SafeMode::SunlitAhead(double t) const {
  for (double dt : {0.0, c_.T_u + c_.eclipse_margin_s}) {
    const double r = p_N_.norm();
    const Eigen::Vector3d p = p_N_ + v_N_ * dt - 0.5 * constants::kEgm96_Mu / (r * r * r) * p_N_ * dt * dt;
    const Eigen::Vector3d s = astro::SunPositionN(epoch_, ToNs(t + dt));
    if (astro::SunlitFraction(p, s, astro::ShadowModel::kConical) < 1.0) return false;
  }
  return true;
}

Quat SafeMode::TargetNow(const Eigen::Vector3d& s_N) const {
  const Eigen::Vector3d n_N = p_N_.cross(v_N_).normalized();
  const bool later = status_.stage >= SafeStage::kAveraging && have_means_;
  if (later && c_.retarget == Retarget::kMeanB2 && target_dir_N_) return SunTargetAttitude(*target_dir_N_, n_N);
  if (later && c_.retarget == Retarget::kOffsetCompensated) return SunTargetAttitude(offset_correction_ * s_N, n_N);
  return SunTargetAttitude(s_N, n_N);
}

void SafeMode::OnAscendingNode(double t) {
  if (e0_count_ > 0) status_.e0_orbit_mean = e0_sum_ / e0_count_;
  const bool had_e0 = e0_count_ > 0;
  const int finished = status_.orbit;
  status_.orbit = finished + 1;
  const int n = status_.orbit;
  if (status_.stage >= SafeStage::kAveraging && b2_sum_N_.norm() > 0) {
    last_b2m_N_ = b2_sum_N_.normalized();
    if (sun_sum_B_.norm() > 0) last_sun_mean_B_ = sun_sum_B_.normalized();
    if (c_.retarget == Retarget::kOffsetCompensated && sun_sum_N_.norm() > 0) {
      // The body hung at b2m while the Sun was at s_mean: aim the next orbit's target off by that rotation.
      offset_correction_ = (Quat::FromTwoVectors(last_b2m_N_, sun_sum_N_.normalized()) * offset_correction_).normalized();
    }
    have_means_ = true;
  }
  switch (status_.stage) {
    case SafeStage::kRateDamping:
      break;
    case SafeStage::kSunAcquisition:
      if (status_.stage1_end_orbit < 0 && had_e0 && status_.e0_orbit_mean >= c_.e0_threshold) status_.stage1_end_orbit = n;
      if (status_.stage1_end_orbit > 0 && n >= c_.first_averaging_orbit) status_.stage = SafeStage::kAveraging;
      break;
    case SafeStage::kAveraging:
      ++averaging_done_;
      if (c_.retarget == Retarget::kMeanB2 && have_means_) target_dir_N_ = last_b2m_N_;
      if (averaging_done_ >= c_.averaging_orbits) {
        status_.stage = SafeStage::kPanelTurn;
        status_.panel_turn_orbit = n;
        turn_due_ = true;
      }
      break;
    case SafeStage::kPanelTurn:
      if (c_.retarget == Retarget::kMeanB2 && have_means_) target_dir_N_ = last_b2m_N_;
      if (t - status_.last_turn_time >= c_.panel_turn_period_days * 86400.0) turn_due_ = true;
      break;
  }
  e0_sum_ = 0;
  e0_count_ = 0;
  b2_sum_N_.setZero();
  sun_sum_B_.setZero();
  sun_sum_N_.setZero();
}

SafeModeCommands SafeMode::Control(const SafeModeTick& tick) {
  SafeModeCommands cmd;
  const Eigen::Vector3d s_N = astro::SunPositionN(epoch_, ToNs(tick.t)).normalized();
  const Eigen::Matrix3d J = Inertia(panel_angle_);
  status_.sunlit = SunlitAhead(tick.t);
  Eigen::Vector3d M = Eigen::Vector3d::Zero();
  bool sunlit_only = true;
  if (status_.stage == SafeStage::kRateDamping) {
    if (status_.rate_valid && status_.w_est_B.norm() <= c_.rate_threshold) {
      status_.stage = SafeStage::kSunAcquisition;
      status_.damping_end_time = tick.t;
      law_.Reset();
    } else {
      if (status_.rate_valid) M = -c_.rate_damping_gain * J * status_.w_est_B;
      sunlit_only = false;   // damping uses the magnetorquers all round the orbit
    }
  }
  if (status_.stage >= SafeStage::kSunAcquisition) {
    if (turn_due_ && have_means_) {
      const Eigen::Vector3d b = c_.panel_reference == PanelReference::kMeanB2 ? Eigen::Vector3d(q_NB_.conjugate() * last_b2m_N_)
                                                                            : last_sun_mean_B_;
      status_.gamma_cmd = std::atan2(-b.x(), b.y());
      cmd.send_sad = true;
      cmd.sad_park = false;
      cmd.panel_angle = status_.gamma_cmd;
      status_.last_turn_time = tick.t;
      turn_due_ = false;
    }
    const AttitudeError err = ComputeAttitudeError(TargetNow(s_N), q_NB_);
    status_.e0 = err.e0;
    e0_sum_ += err.e0;
    ++e0_count_;
    if (status_.stage >= SafeStage::kAveraging) {
      b2_sum_N_ += q_NB_ * Eigen::Vector3d::UnitY();
      sun_sum_N_ += s_N;
      if (status_.sunlit) sun_sum_B_ += q_NB_.conjugate() * s_N;
    }
    M = law_.Update(err.epsilon, J);
    if (c_.gravity_gradient_feedforward) {
      const double r = p_N_.norm();
      const Eigen::Vector3d o2_B = q_NB_.conjugate() * (p_N_ / r);
      M -= 3.0 * constants::kEgm96_Mu / (r * r * r) * o2_B.cross(J * o2_B);
    }
  }
  Eigen::Vector3d dipole = Eigen::Vector3d::Zero();
  if (sunlit_only && !status_.sunlit) {
    ++status_.mtb_skipped_eclipse;
  } else if (M.norm() > 0 && status_.b_est_B.norm() > 0) {
    const MtbDecision d = EconomicalDipole(M, status_.b_est_B, c_.T_u, c_.m_max, c_.c_s);
    if (d.on) {
      dipole = d.m_cmd_B;
      ++status_.mtb_on_periods;
    } else {
      ++status_.mtb_skipped_alignment;
    }
  }
  status_.m_cmd_B = dipole;
  cmd.send_mtb = true;
  cmd.m_cmd_B = dipole;
  cmd.hold = c_.T_u;
  return cmd;
}

SafeModeCommands SafeMode::Step(const SafeModeTick& tick) {
  SafeModeCommands cmd;
  if (!started_) {
    started_ = true;
    next_control_t_ = tick.t;
    last_node_t_ = tick.t;
    cmd.send_sad = true;   // safe-mode entry: panels to the parked position
    cmd.sad_park = true;
    status_.gamma_cmd = 0;
  }
  panel_angle_ = tick.panel_angle_meas;
  Navigate(tick);
  if (tick.t >= next_control_t_ - 1e-6 && have_nav_ && !b_window_.empty()) {
    const SafeModeCommands c = Control(tick);
    cmd.send_mtb = c.send_mtb;
    cmd.m_cmd_B = c.m_cmd_B;
    cmd.hold = c.hold;
    if (c.send_sad) {
      cmd.send_sad = true;
      cmd.sad_park = c.sad_park;
      cmd.panel_angle = c.panel_angle;
    }
    while (next_control_t_ <= tick.t + 1e-6) next_control_t_ += c_.T_u;
  }
  if (have_nav_) {
    const Eigen::Vector3d s_N = astro::SunPositionN(epoch_, ToNs(tick.t)).normalized();
    const Eigen::Vector3d p2_N = q_NB_ * Eigen::Vector3d(-std::sin(panel_angle_), std::cos(panel_angle_), 0);
    status_.phi_sp = std::acos(std::clamp(p2_N.dot(s_N), -1.0, 1.0));
  }
  return cmd;
}

}  // namespace satsim::fsw
