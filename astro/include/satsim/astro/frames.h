// Frames and rotations (see docs/frames.md for the letters and the quaternion convention).
//
// Quaternions: Eigen::Quaterniond, Hamilton product, scalar first in messages and files.
// q_AB rotates a vector expressed in B into A:  v_A = q_AB * v_B  (active rotation of B's axes onto A).
// Composition by matching labels: q_AC = q_AB * q_BC. Kinematics: dq_AB/dt = 1/2 q_AB * (0, w_AB_B).
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "satsim/astro/constants.h"

namespace satsim::astro {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// Rotation of the Earth-fixed frame E relative to inertial N by the sidereal angle gmst about z:
// q_NE (so that v_N = q_NE * v_E).
inline Quat EarthFixedAttitude(double gmst) { return Quat(Eigen::AngleAxisd(gmst, Vec3::UnitZ())); }

// A point B's position and velocity in the Earth-fixed frame E (a GNSS fix: p_EB_E, v_EB_E, E's origin
// at N's) in the inertial frame N, at Earth rotation angle gmst: p_NB_N = q_NE p_EB_E,
// v_NB_N = q_NE v_EB_E + w_NE_N × p_NB_N with the Earth's mean rate (IERS 2010). The one conversion the
// FSW's navigations use.
struct InertialPositionVelocity {
  Vec3 p_NB_N;
  Vec3 v_NB_N;
};
inline InertialPositionVelocity EarthFixedToInertial(double gmst, const Vec3& p_EB_E, const Vec3& v_EB_E) {
  const Quat q_NE = EarthFixedAttitude(gmst);
  const Vec3 w_NE_N(0, 0, constants::kIers2010_EarthRate);
  InertialPositionVelocity out;
  out.p_NB_N = q_NE * p_EB_E;
  out.v_NB_N = q_NE * v_EB_E + w_NE_N.cross(out.p_NB_N);
  return out;
}

// Scalar-first array <-> quaternion.
inline Quat QuatFromArray(const double* q) { return Quat(q[0], q[1], q[2], q[3]); }
inline void QuatToArray(const Quat& q, double* out) {
  out[0] = q.w(); out[1] = q.x(); out[2] = q.y(); out[3] = q.z();
}

// d(q_AB)/dt for angular velocity w_AB_B, as scalar-first components.
inline Eigen::Vector4d QuatDerivative(const Quat& q_AB, const Vec3& w_AB_B) {
  const Quat w(0.0, w_AB_B.x(), w_AB_B.y(), w_AB_B.z());
  const Quat d = q_AB * w;
  return 0.5 * Eigen::Vector4d(d.w(), d.x(), d.y(), d.z());
}

}  // namespace satsim::astro
