#include "satsim/fsw/attitude_math.h"

#include <cmath>
#include <stdexcept>

namespace satsim::fsw {

Quat QuatFromMatrixShepperd(const Mat3& R) {
  // 4 q_i^2 candidates: i = 0 (scalar), 1, 2, 3.
  const double tr = R.trace();
  const double c[4] = {1 + tr, 1 + 2 * R(0, 0) - tr, 1 + 2 * R(1, 1) - tr, 1 + 2 * R(2, 2) - tr};
  int k = 0;
  for (int i = 1; i < 4; ++i) {
    if (c[i] > c[k]) k = i;
  }
  const double s = 2.0 * std::sqrt(c[k]);   // 4 q_k
  double w, x, y, z;
  switch (k) {
    case 0:
      w = s / 4;
      x = (R(2, 1) - R(1, 2)) / s;
      y = (R(0, 2) - R(2, 0)) / s;
      z = (R(1, 0) - R(0, 1)) / s;
      break;
    case 1:
      x = s / 4;
      w = (R(2, 1) - R(1, 2)) / s;
      y = (R(0, 1) + R(1, 0)) / s;
      z = (R(0, 2) + R(2, 0)) / s;
      break;
    case 2:
      y = s / 4;
      w = (R(0, 2) - R(2, 0)) / s;
      x = (R(0, 1) + R(1, 0)) / s;
      z = (R(1, 2) + R(2, 1)) / s;
      break;
    default:
      z = s / 4;
      w = (R(1, 0) - R(0, 1)) / s;
      x = (R(0, 2) + R(2, 0)) / s;
      y = (R(1, 2) + R(2, 1)) / s;
  }
  Quat q(w, x, y, z);
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q.normalized();
}

Quat SunTargetAttitude(const Vec3& u_N, const Vec3& n_N) {
  const Vec3 s2 = u_N.normalized();
  const Vec3 c = s2.cross(n_N.normalized());
  if (c.norm() < 1e-9) throw std::domain_error("target direction parallel to the orbit normal: frame S undefined");
  const Vec3 s3 = c.normalized();
  const Vec3 s1 = s2.cross(s3);
  Mat3 R_NS;
  R_NS.col(0) = s1;
  R_NS.col(1) = s2;
  R_NS.col(2) = s3;
  return QuatFromMatrixShepperd(R_NS);
}

AttitudeError ComputeAttitudeError(const Quat& q_NS, const Quat& q_NB) {
  Quat E = q_NS.conjugate() * q_NB;
  if (E.w() < 0) E.coeffs() = -E.coeffs();
  AttitudeError out;
  out.e0 = E.w();
  out.e = E.vec();
  out.epsilon = -4.0 * out.e / (1.0 + out.e0);
  out.angle = 2.0 * std::atan2(out.e.norm(), out.e0);
  return out;
}

Vec3 RateFromQuaternions(const Quat& q0, const Quat& q1, double dt) {
  Quat d = q0.conjugate() * q1;
  if (d.w() < 0) d.coeffs() = -d.coeffs();
  const double vn = d.vec().norm();
  if (vn < 1e-15) return Vec3::Zero();
  const double angle = 2.0 * std::atan2(vn, d.w());
  return d.vec() / vn * angle / dt;
}

}  // namespace satsim::fsw
