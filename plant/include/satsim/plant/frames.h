// Frames and rotations (see docs/frames.md for the letters and the quaternion convention).
//
// Quaternions: Eigen::Quaterniond, Hamilton product, scalar first in messages and files.
// q_AB rotates a vector expressed in B into A:  v_A = q_AB * v_B  (active rotation of B's axes onto A).
// Composition by matching labels: q_AC = q_AB * q_BC. Kinematics: dq_AB/dt = 1/2 q_AB * (0, w_AB_B).
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

namespace satsim::plant {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// Rotation of the Earth-fixed frame E relative to inertial N by the sidereal angle gmst about z:
// q_NE (so that v_N = q_NE * v_E).
inline Quat EarthFixedAttitude(double gmst) { return Quat(Eigen::AngleAxisd(gmst, Vec3::UnitZ())); }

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

}  // namespace satsim::plant
