#include "satsim/fsw/cmg_slew_controller.h"

#include <algorithm>
#include <cmath>

#include "satsim/astro/constants.h"
#include "satsim/astro/frames.h"

namespace satsim::fsw {

void CmgSlewController::OnGnssFix(int64_t fix_time_ns, const Vec3& p_EB_E, const Vec3& v_EB_E) {
  const auto pv = astro::EarthFixedToInertial(epoch_.Gmst(fix_time_ns), p_EB_E, v_EB_E);
  p_NB_N_ = pv.p_NB_N;
  v_NB_N_ = pv.v_NB_N;
  t_fix_ = fix_time_ns * 1e-9;
  have_orbit_ = true;
}

void CmgSlewController::OnAttitude(const Quat& q_NB, const Vec3& w_NB_B) {
  q_NB_ = q_NB;
  w_NB_B_ = w_NB_B;
  have_att_ = true;
}

void CmgSlewController::OnGimbals(const Gimbals& alpha) {
  alpha_ = alpha;
  have_cmg_ = true;
}

CmgSlewController::Command CmgSlewController::Step(double t) {
  Command out;
  planned_now_ = false;
  if (!(have_orbit_ && have_att_ && have_cmg_)) return out;
  // The orbital frame now: the last fix carried forward (central gravity over < 1 s).
  const double dt = t - t_fix_, r = p_NB_N_.norm();
  const Vec3 a_N = -constants::kEgm96_Mu / (r * r * r) * p_NB_N_;
  Vec3 w_NL_L;
  const Quat q_NL = OrbitalFrameL(p_NB_N_ + v_NB_N_ * dt + 0.5 * a_N * dt * dt, v_NB_N_ + a_N * dt, &w_NL_L);
  const CmgGeometry geo = CmgGeometry::FromAngles(alpha_);
  const Vec3 H_B = c_.h0 * geo.H();
  if (!planned_) Plan(q_NL, H_B, w_NL_L, t);
  const SlewReference ref = t < c_.slew_start ? hold_ : slew_.At(t);
  const TrackingState ts = TrackingTorque(c_.J, q_NB_, w_NB_B_, H_B, q_NL, w_NL_L, ref, c_.gains);
  const SteeringResult u = Steer(alpha_, ts.M, c_.h0, c_.steer);
  if (u.singular_case != 0) ++singular_steps_;
  if (u.limited) ++limited_steps_;
  out.active = true;
  out.gimbal_rate = u.u;
  out.slewing = t < c_.slew_start + slew_.duration();
  out.w_est_B = w_NB_B_;
  out.e0 = std::cos(ts.error.norm() / 2);
  return out;
}

// At the first step with data: the hold reference, the slew, and the optimal configuration for the CMG
// momentum expected at the end of the slew (total momentum kept, the body at rest in L).
void CmgSlewController::Plan(const Quat& q_NL, const Vec3& H_B, const Vec3& w_NL_L, double t) {
  const Quat q_LB0 = (q_NL.conjugate() * q_NB_).normalized();
  hold_.q_LR = q_LB0;
  slew_ = EigenAxisSlew(q_LB0, c_.target_q_LB, std::max(t, c_.slew_start), c_.slew_duration, c_.limits);
  const Vec3 h_N = q_NB_ * (c_.J * w_NB_B_ + H_B);
  const Quat q_NB_end = q_NL * c_.target_q_LB;
  const Vec3 w_end_B = c_.target_q_LB.conjugate() * w_NL_L;
  const Vec3 H_end_B = q_NB_end.conjugate() * h_N - c_.J * w_end_B;
  opt_ = OptimizeDelta(H_end_B / c_.h0, c_.scan_step, 1e-9, CmgGeometry::FromAngles(alpha_).Delta());
  c_.steer.delta0 = opt_.delta0;
  planned_ = true;
  planned_now_ = true;
}

}  // namespace satsim::fsw
