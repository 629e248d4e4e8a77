// On-board magnetic-field monitor: a first-order low-pass filter of the magnetometer and the
// derivative of the body-frame field (B-dot), from which the body rate normal to the field is bounded:
// |w x b| = |b_dot| for a field that is slowly varying in inertial space, so
// w_perp = b x b_dot / |b|^2 is the part of the body rate normal to the field.
#pragma once

#include <Eigen/Dense>
#include <cstdint>

namespace satsim::fsw {

struct FieldMonitorConfig {
  double filter_time_constant = 0.0;   // [s] low-pass time constant; 0 = no filtering
};

class FieldMonitor {
 public:
  explicit FieldMonitor(const FieldMonitorConfig& config) : config_(config) {}
  // A valid measurement b_meas_B [T] taken at sim time t [s].
  void Update(double t, const Eigen::Vector3d& b_meas_B);
  const Eigen::Vector3d& b_est_B() const { return b_est_B_; }
  const Eigen::Vector3d& b_dot_B() const { return b_dot_B_; }
  // [rad/s] body rate normal to the field (sign: w_perp such that b_dot = -w_perp x b).
  Eigen::Vector3d w_perp_B() const;
  uint64_t samples() const { return samples_; }

 private:
  FieldMonitorConfig config_;
  Eigen::Vector3d b_est_B_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_dot_B_ = Eigen::Vector3d::Zero();
  double t_last_ = 0.0;
  uint64_t samples_ = 0;
};

}  // namespace satsim::fsw
