#include "satsim/fsw/magnetic_control.h"

#include <cmath>
#include <complex>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace satsim::fsw {

DigitalLawGains DesignDigitalLaw(double T, const DigitalLawPrototype& p) {
  if (!(T > 0)) throw std::invalid_argument("T_u must be > 0");
  if (!(p.natural_frequency > 0 && p.damping > 0 && p.damping < 1 && p.third_pole > 0)) {
    throw std::invalid_argument("digital law prototype: w_n > 0, 0 < zeta < 1, w_3 > 0");
  }
  const double wn = p.natural_frequency, z = p.damping;
  const std::complex<double> s(-z * wn, wn * std::sqrt(1 - z * z));
  const std::complex<double> p1 = std::exp(s * T);
  const double p3 = std::exp(-p.third_pole * T);
  // (z - p1)(z - conj p1)(z - p3): s1 = sum, s2 = sum of pairs, s3 = product.
  const double re = 2 * p1.real(), mod2 = std::norm(p1);
  const double s1 = re + p3, s2 = mod2 + re * p3, s3 = mod2 * p3;
  DigitalLawGains g;
  g.T_u = T;
  g.k_u = wn * wn;
  const double a = g.k_u * T * T / 2;
  g.k_b = (s1 + s2 + s3 - 3) / 4;
  const double P = (2 + g.k_b - s1) / a;
  const double D = (g.k_b - s3) / a;
  g.k_p = P;
  g.k_c = D + P * g.k_b;
  return g;
}

Eigen::Vector3cd ClosedLoopPoles(const DigitalLawGains& g) {
  const double a = g.k_u * g.T_u * g.T_u / 2, P = g.k_p, D = g.k_c - g.k_p * g.k_b;
  // z^3 + c2 z^2 + c1 z + c0
  const double c2 = -2 - g.k_b + a * P, c1 = 1 + 2 * g.k_b + a * P + a * D, c0 = -g.k_b + a * D;
  Eigen::Matrix3d companion;
  companion << -c2, -c1, -c0, 1, 0, 0, 0, 1, 0;
  return companion.eigenvalues();
}

Eigen::Vector3d DigitalLaw::Update(const Eigen::Vector3d& eps, const Eigen::Matrix3d& J) {
  const Eigen::Vector3d M = J * (g_.k_u * (state_ + g_.k_p * eps));
  state_ = g_.k_b * state_ + g_.k_c * eps;
  return M;
}

MtbDecision EconomicalDipole(const Eigen::Vector3d& M_B, const Eigen::Vector3d& b_meas_B, double T_u, double m_max,
                             double c_s) {
  MtbDecision d;
  const double B = b_meas_B.norm();
  const Eigen::Vector3d dI = T_u * M_B;
  if (B <= 0 || dI.norm() <= 0) return d;
  const Eigen::Vector3d b = b_meas_B / B;
  d.alignment = std::abs(b.dot(dI.normalized()));
  if (d.alignment > c_s) return d;
  const Eigen::Vector3d dI_mb = b.cross(dI.cross(b));   // normal part of the impulse
  const double mag = dI_mb.norm();
  if (mag <= 0) return d;
  const Eigen::Vector3d i = dI_mb / mag;
  Eigen::Vector3d L = (mag / T_u) * b.cross(i) / B;
  const double peak = L.cwiseAbs().maxCoeff();
  if (peak > m_max) {
    L *= m_max / peak;   // keep the direction: the torque direction is what the law asks for
    d.limited = true;
  }
  d.on = true;
  d.m_cmd_B = L;
  return d;
}

}  // namespace satsim::fsw
