// Paper 001's CMG slew controller (docs/cmg.md): navigation from the GNSS fix and the attitude sensor, the
// orbital frame L carried forward from the last fix, the slew plan (hold, eigen-axis slew, hold the target)
// and the optimal CMG configuration for the momentum expected at the slew's end, tracking torque and
// steering. No DDS, no ports: the cmg_slew node feeds it its samples and writes what it returns. It never
// sees plant truth.
#pragma once

#include "satsim/astro/epoch.h"
#include "satsim/fsw/attitude_math.h"
#include "satsim/fsw/cmg_steering.h"
#include "satsim/fsw/slew_guidance.h"

namespace satsim::fsw {

struct CmgSlewConfig {
  Mat3 J = Mat3::Identity();        // [kg m^2] the body's inertia (panels locked)
  double h0 = 5;                    // [N m s] rotor momentum of each CMG
  Quat target_q_LB = Quat::Identity();   // the attitude to reach, relative to the orbital frame L
  double slew_start = 1;            // [s] sim time the slew starts (hold before)
  double slew_duration = 10;        // [s] requested (stretched if the limits need it)
  SlewLimits limits;
  TrackingGains gains;
  SteeringConfig steer;             // (its delta0 is set by the plan)
  double scan_step = 0.01;          // the configuration optimizer's step
};

class CmgSlewController {
 public:
  CmgSlewController(const CmgSlewConfig& config, const astro::Epoch& epoch) : c_(config), epoch_(epoch) {}

  // Inputs, each as it arrives (invalid samples are the caller's to skip).
  void OnGnssFix(int64_t fix_time_ns, const Vec3& p_EB_E, const Vec3& v_EB_E);
  void OnAttitude(const Quat& q_NB, const Vec3& w_NB_B);
  void OnGimbals(const Gimbals& alpha);

  struct Command {
    bool active = false;            // false until orbit, attitude and gimbals are all known: command nothing
    bool slewing = false;           // t before the slew's end (else holding the target)
    Gimbals gimbal_rate = Gimbals::Zero();   // [rad/s]
    Vec3 w_est_B = Vec3::Zero();    // [rad/s] the rate it works with
    double e0 = 1;                  // cos(|attitude error| / 2)
  };
  // The command at sim time t [s]; plans at the first call with every input known.
  Command Step(double t);

  bool planned() const { return planned_; }
  bool planned_now() const { return planned_now_; }   // the last Step made the plan
  const EigenAxisSlew& slew() const { return slew_; }
  const OptimalConfiguration& optimum() const { return opt_; }
  uint64_t singular_steps() const { return singular_steps_; }
  uint64_t limited_steps() const { return limited_steps_; }

 private:
  void Plan(const Quat& q_NL, const Vec3& H_B, const Vec3& w_NL_L, double t);

  CmgSlewConfig c_;
  astro::Epoch epoch_;
  OptimalConfiguration opt_;
  EigenAxisSlew slew_;
  SlewReference hold_;
  bool planned_ = false, planned_now_ = false, have_orbit_ = false, have_att_ = false, have_cmg_ = false;
  Vec3 p_NB_N_ = Vec3::Zero(), v_NB_N_ = Vec3::Zero(), w_NB_B_ = Vec3::Zero();
  double t_fix_ = 0;
  Quat q_NB_ = Quat::Identity();
  Gimbals alpha_ = Gimbals::Zero();
  uint64_t singular_steps_ = 0, limited_steps_ = 0;
};

}  // namespace satsim::fsw
