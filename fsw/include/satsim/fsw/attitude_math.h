// Attitude algebra of paper 000 (docs/frames.md for the convention; docs/safe_mode.md for the design).
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

namespace satsim::fsw {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// Quaternion of a rotation matrix R_AB (v_A = R_AB v_B) by Shepperd's (the paper's "Stanley's") method:
// the largest of 4 q_i^2 is taken first, so no 0/0 occurs. Result q_AB with q_AB.w() >= 0.
Quat QuatFromMatrixShepperd(const Mat3& R_AB);

// The paper's target frame S (eq. 3): s2 = u, s3 = u x n / |u x n|, s1 = s2 x s3, for the unit vector u
// (the Sun direction, or the orbit-mean b2 in stage 2) and the orbit normal n, both in N.
// Returns q_NS (eq. 4). Throws std::domain_error when u is parallel to n.
Quat SunTargetAttitude(const Vec3& u_N, const Vec3& n_N);

// The error of B relative to the target S: E = q_SB = q_NS* q_NB, taken with e0 >= 0 (the shorter way),
// sigma = e / (1 + e0) (modified Rodrigues parameters), rho = 4 sigma, epsilon = -rho.
struct AttitudeError {
  double e0 = 1;           // scalar part of E
  Vec3 e = Vec3::Zero();   // vector part of E (components in B)
  Vec3 epsilon = Vec3::Zero();   // [rad] error vector of the digital law (7), = -4 e / (1 + e0)
  double angle = 0;        // [rad] rotation angle of E
};
AttitudeError ComputeAttitudeError(const Quat& q_NS, const Quat& q_NB);

// Angular rate from two attitudes dt apart: w_NB_B = 2 vec(q(t)* q(t+dt)) / dt (exact for a constant rate
// to first order in the angle: the rotation vector of the increment divided by dt).
Vec3 RateFromQuaternions(const Quat& q_NB_0, const Quat& q_NB_1, double dt);

}  // namespace satsim::fsw
