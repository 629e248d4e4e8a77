#include "satsim/fsw/slew_guidance.h"

#include <algorithm>
#include <cmath>

namespace satsim::fsw {

EigenAxisSlew::EigenAxisSlew(const Quat& q_LB0, const Quat& q_LB1, double t0, double duration, const SlewLimits& lim)
    : q0_(q_LB0), t0_(t0), T_(duration) {
  Quat d = q_LB0.conjugate() * q_LB1;
  if (d.w() < 0) d.coeffs() = -d.coeffs();
  const double vn = d.vec().norm();
  theta_ = 2 * std::atan2(vn, d.w());
  axis_ = vn > 1e-15 ? Vec3(d.vec() / vn) : Vec3::UnitX();
  const double T_rate = 2 * theta_ / lim.max_rate, T_accel = std::sqrt(2 * M_PI * theta_ / lim.max_accel);
  const double T_min = std::max(T_rate, T_accel);
  if (T_min > T_) {
    T_ = T_min;
    stretched_ = true;
  }
  T_ = std::max(T_, 1e-6);
}

SlewReference EigenAxisSlew::At(double t) const {
  const double tau = std::clamp((t - t0_) / T_, 0.0, 1.0);
  const double phi = theta_ * (tau - std::sin(2 * M_PI * tau) / (2 * M_PI));
  const double rate = (tau > 0 && tau < 1) ? theta_ / T_ * (1 - std::cos(2 * M_PI * tau)) : 0.0;
  const double acc = (tau > 0 && tau < 1) ? 2 * M_PI * theta_ / (T_ * T_) * std::sin(2 * M_PI * tau) : 0.0;
  SlewReference r;
  r.q_LR = (q0_ * Quat(Eigen::AngleAxisd(phi, axis_))).normalized();
  r.w_LR_R = axis_ * rate;   // the axis is the same in R and in B0
  r.a_LR_R = axis_ * acc;
  return r;
}

TrackingState TrackingTorque(const Mat3& J, const Quat& q_NB, const Vec3& w_NB_B, const Vec3& H_B, const Quat& q_NL,
                             const Vec3& w_NL_L, const SlewReference& ref, const TrackingGains& g) {
  const Quat q_NR = q_NL * ref.q_LR;
  const Vec3 w_NL_R = ref.q_LR.conjugate() * w_NL_L;
  const Vec3 w_NR_R = w_NL_R + ref.w_LR_R;
  const Vec3 a_NR_R = ref.a_LR_R - ref.w_LR_R.cross(w_NL_R);   // w_NL constant in L
  Quat q_RB = q_NR.conjugate() * q_NB;
  if (q_RB.w() < 0) q_RB.coeffs() = -q_RB.coeffs();
  TrackingState s;
  s.error = 2 * q_RB.vec();
  const Vec3 w_NR_B = q_RB.conjugate() * w_NR_R;
  s.w_err_B = w_NB_B - w_NR_B;
  const Vec3 a_ff = q_RB.conjugate() * a_NR_R - s.w_err_B.cross(w_NR_B);
  const double wc = g.bandwidth;
  s.M = J * (a_ff - wc * wc * s.error - 2 * g.damping * wc * s.w_err_B) + w_NB_B.cross(J * w_NB_B + H_B);
  return s;
}

Quat OrbitalFrameL(const Vec3& p_N, const Vec3& v_N, Vec3* w_NL_L) {
  const Vec3 h = p_N.cross(v_N);
  const Vec3 z = p_N.normalized(), y = h.normalized(), x = y.cross(z);
  Mat3 R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  if (w_NL_L) *w_NL_L = Vec3(0, h.norm() / p_N.squaredNorm(), 0);
  return QuatFromMatrixShepperd(R);
}

}  // namespace satsim::fsw
