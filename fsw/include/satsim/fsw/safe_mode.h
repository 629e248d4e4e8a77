// The magnetorquer-only safe mode of paper 000 (docs/safe_mode.md): on-board navigation from the GNSS
// receiver, magnetometer filtering, the mode sequence (rate damping, stage 1 Sun acquisition, stage 2
// per-orbit averaging, stage 3 panel turn), the digital law (7) and the economical law (5).
// No DDS: the FSW node feeds it one tick per sensor period and sends what it returns.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <deque>
#include <optional>
#include <string>

#include "satsim/fsw/attitude_math.h"
#include "satsim/fsw/magnetic_control.h"
#include "satsim/astro/epoch.h"

namespace satsim::fsw {

enum class SafeStage { kRateDamping = 0, kSunAcquisition = 1, kAveraging = 2, kPanelTurn = 3 };
// Where the target frame's s2 axis points in stages 2 and 3.
enum class Retarget {
  kMeanB2,   // the paper, literally: the previous orbit's mean b2 in place of s
  kSun,      // the Sun direction throughout (stage 2 only measures the mean b2)
  kOffsetCompensated,   // the Sun direction turned by the rotation that takes the orbit-mean b2 to the
                        // orbit-mean Sun direction: the body's mean offset is aimed off in advance
};
// What the panel angle gamma aligns the panel normal with (in body axes at the turn).
enum class PanelReference {
  kMeanB2,    // the paper's formula: the previous orbit's mean b2 in body axes at t_iii
  kMeanSun,   // the stated aim: the previous orbit's sunlit-mean Sun direction in body axes
};

struct SafeModeConfig {
  std::string epoch_utc;                    // the on-board clock's epoch (sim time 0)
  double T_u = 16.0;                        // [s] control period
  double m_max = 50.0;                      // [A m^2] per-axis dipole limit (the paper's l^m; scenario l_max_Am2)
  double c_s = 0.7;                         // [-] skip threshold of law (5)
  DigitalLawPrototype prototype;
  Eigen::Matrix3d J_parked = Eigen::Vector3d(812, 587, 910).asDiagonal();   // [kg m^2] with the panels parked
  Eigen::Vector3d panel_J = Eigen::Vector3d(16, 8, 10);                      // [kg m^2] each panel's Jx, Jy, Jz
  double rate_threshold = 0.1 * M_PI / 180; // [rad/s] end of rate damping
  double rate_damping_gain = 0.01;          // [1/s] M = -k J w during damping
  double e0_threshold = 0.9;                // stage 1 ends when the orbit mean of e0 reaches it
  int first_averaging_orbit = 4;            // stage 2 starts at this orbit at the earliest
  int averaging_orbits = 3;                 // orbits of stage 2 (4, 5, 6): stage 3 at orbit 7
  double panel_turn_period_days = 15.2;     // panels turned twice a month after the first turn
  Retarget retarget = Retarget::kMeanB2;
  PanelReference panel_reference = PanelReference::kMeanB2;
  int magnetometer_filter_samples = 4;      // mean of the last N valid samples
  double eclipse_margin_s = 2.0;            // [s] the MTB is on only if sunlit until T_u + margin later
  double rate_window_s = 16.0;              // [s] GNSS attitude difference window for the rate estimate
  bool gravity_gradient_feedforward = false;   // beyond the paper: subtract the on-board estimate of M^g
};

// One tick of sensor data (the FSW runs at the sensor period).
struct SafeModeTick {
  double t = 0;                             // [s] on-board time since the epoch
  bool gnss_valid = false;
  Eigen::Vector3d p_EB_E = Eigen::Vector3d::Zero(), v_EB_E = Eigen::Vector3d::Zero();
  Quat q_EB = Quat::Identity();
  bool mag_valid = false;
  Eigen::Vector3d b_meas_B = Eigen::Vector3d::Zero();   // [T]
  double panel_angle_meas = 0;              // [rad] from the drive's position feedback
};

struct SafeModeCommands {
  bool send_mtb = false;                    // a magnetorquer command this tick
  Eigen::Vector3d m_cmd_B = Eigen::Vector3d::Zero();
  double hold = 0;                          // [s]
  bool send_sad = false;
  bool sad_park = false;                    // PARK (true) or GOTO panel_angle (false)
  double panel_angle = 0;                   // [rad]
};

struct SafeModeStatus {
  SafeStage stage = SafeStage::kRateDamping;
  int orbit = 1;                            // orbits counted from ascending-node passages (1 at the start)
  double e0 = 0, e0_orbit_mean = 0;         // present and the last completed orbit's
  double phi_sp = 0;                        // [rad] on-board estimate of angle(n^p, s)
  double gamma_cmd = 0;                     // [rad]
  Eigen::Vector3d m_cmd_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_est_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_est_B = Eigen::Vector3d::Zero();
  bool rate_valid = false;
  bool sunlit = false;                      // on-board: sunlit over the coming control period
  int stage1_end_orbit = -1;                // orbit at whose start stage 1 ended (-1: not yet)
  int panel_turn_orbit = -1;                // orbit at whose start the first panel turn was commanded
  double damping_end_time = -1;             // [s]
  double last_turn_time = -1;               // [s]
  uint64_t mtb_on_periods = 0, mtb_skipped_alignment = 0, mtb_skipped_eclipse = 0;
};

class SafeMode {
 public:
  explicit SafeMode(const SafeModeConfig& config);
  SafeModeCommands Step(const SafeModeTick& tick);
  const SafeModeStatus& status() const { return status_; }
  const DigitalLawGains& gains() const { return law_.gains(); }
  Eigen::Matrix3d Inertia(double gamma) const;

 private:
  void Navigate(const SafeModeTick& tick);
  void OnAscendingNode(double t);
  SafeModeCommands Control(const SafeModeTick& tick);
  bool SunlitAhead(double t) const;
  Quat TargetNow(const Eigen::Vector3d& s_N) const;

  SafeModeConfig c_;
  astro::Epoch epoch_;
  DigitalLaw law_;
  SafeModeStatus status_;
  // navigation
  bool have_nav_ = false;
  double t_nav_ = 0;
  Eigen::Vector3d p_N_ = Eigen::Vector3d::Zero(), v_N_ = Eigen::Vector3d::Zero();
  Quat q_NB_ = Quat::Identity();
  std::deque<std::pair<double, Quat>> q_history_;
  std::deque<Eigen::Vector3d> b_window_;
  // control
  double next_control_t_ = 0;
  double last_node_t_ = 0;
  bool started_ = false;
  // per-orbit sums
  double e0_sum_ = 0;
  int e0_count_ = 0;
  Eigen::Vector3d b2_sum_N_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sun_sum_B_ = Eigen::Vector3d::Zero();
  int averaging_done_ = 0;
  std::optional<Eigen::Vector3d> target_dir_N_;   // stage 2/3 target direction (kMeanB2), else the Sun
  Eigen::Vector3d last_b2m_N_ = Eigen::Vector3d::UnitY(), last_sun_mean_B_ = Eigen::Vector3d::UnitY();
  Eigen::Vector3d sun_sum_N_ = Eigen::Vector3d::Zero();
  Quat offset_correction_ = Quat::Identity();   // kOffsetCompensated: applied to the Sun direction
  bool have_means_ = false;
  bool turn_due_ = false;
  double panel_angle_ = 0;
};

}  // namespace satsim::fsw
