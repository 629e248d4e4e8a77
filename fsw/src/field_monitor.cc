#include "satsim/fsw/field_monitor.h"

namespace satsim::fsw {

void FieldMonitor::Update(double t, const Eigen::Vector3d& b_meas_B) {
  if (samples_ == 0) {
    b_est_B_ = b_meas_B;
  } else {
    const double dt = t - t_last_;
    if (dt <= 0) return;
    const double alpha = config_.filter_time_constant > 0 ? dt / (config_.filter_time_constant + dt) : 1.0;
    const Eigen::Vector3d b_new = b_est_B_ + alpha * (b_meas_B - b_est_B_);
    b_dot_B_ = (b_new - b_est_B_) / dt;
    b_est_B_ = b_new;
  }
  t_last_ = t;
  ++samples_;
}

Eigen::Vector3d FieldMonitor::w_perp_B() const {
  const double b2 = b_est_B_.squaredNorm();
  if (b2 <= 0) return Eigen::Vector3d::Zero();
  // In body axes db/dt = -w x b (inertial field constant): b x db/dt = -b x (w x b) = -w_perp |b|^2.
  return -b_est_B_.cross(b_dot_B_) / b2;
}

}  // namespace satsim::fsw
