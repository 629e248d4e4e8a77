#include "satsim/devices/gnss.h"

#include <cmath>
#include <stdexcept>

namespace satsim::devices {

GnssTruth GnssTruth::FromInertial(const Eigen::Vector3d& p_NB_N, const Eigen::Vector3d& v_NB_N,
                                  const Eigen::Quaterniond& q_NB, double gmst, double earth_rate) {
  const Eigen::Quaterniond q_NE(Eigen::AngleAxisd(gmst, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d w_NE_N(0, 0, earth_rate);
  GnssTruth t;
  t.p_EB_E = q_NE.conjugate() * p_NB_N;
  t.v_EB_E = q_NE.conjugate() * (v_NB_N - w_NE_N.cross(p_NB_N));
  t.q_EB = (q_NE.conjugate() * q_NB).normalized();
  return t;
}

GnssReceiver::GnssReceiver(const GnssConfig& config) : config_(config), rng_(config.seed) {
  if (!(config.rate_hz > 0)) throw std::invalid_argument("gnss rate_hz must be > 0");
  if (!(config.position_sigma >= 0 && config.velocity_sigma >= 0 && config.attitude_sigma >= 0)) {
    throw std::invalid_argument("gnss noise sigmas must be >= 0");
  }
  for (const auto& o : config.outages) {
    if (!(o.end_s > o.start_s)) throw std::invalid_argument("gnss outage must end after it starts");
  }
}

GnssFix GnssReceiver::Measure(double t, const GnssTruth& truth) {
  Eigen::Matrix<double, 9, 1> n;
  for (int i = 0; i < 9; ++i) n[i] = normal_(rng_);
  switch (config_.health) {
    case Health::kOff:
    case Health::kFailed:
      return {};
    case Health::kStuck:
      return last_;
    default:
      break;
  }
  for (const auto& o : config_.outages) {
    if (t >= o.start_s && t < o.end_s) return {};
  }
  const double k = config_.health == Health::kNoisy ? config_.failure_noise_factor : 1.0;
  GnssFix f;
  f.p_EB_E = truth.p_EB_E + k * config_.position_sigma * n.segment<3>(0);
  if (config_.health == Health::kBiased) f.p_EB_E += config_.failure_position_bias_E;
  f.v_EB_E = truth.v_EB_E + k * config_.velocity_sigma * n.segment<3>(3);
  const Eigen::Vector3d dtheta = k * config_.attitude_sigma * n.segment<3>(6);
  const double angle = dtheta.norm();
  const Eigen::Quaterniond dq = angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, dtheta / angle))
                                          : Eigen::Quaterniond::Identity();
  f.q_EB = (truth.q_EB * dq).normalized();
  f.valid = true;
  last_ = f;
  return f;
}

}  // namespace satsim::devices
