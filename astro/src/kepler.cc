#include "satsim/astro/kepler.h"

#include <cmath>
#include <stdexcept>

namespace satsim::astro {

CartesianState ElementsToCartesian(const OrbitalElements& el, double mu) {
  if (!(el.eccentricity >= 0.0 && el.eccentricity < 1.0)) {
    throw std::invalid_argument("ElementsToCartesian: eccentricity must be in [0, 1)");
  }
  const double p = el.semi_major_axis * (1.0 - el.eccentricity * el.eccentricity);
  const double nu = el.true_anomaly;
  const double r = p / (1.0 + el.eccentricity * std::cos(nu));
  // Perifocal frame: x to perigee, z along the orbit normal.
  const Vec3 p_pf(r * std::cos(nu), r * std::sin(nu), 0.0);
  const double k = std::sqrt(mu / p);
  const Vec3 v_pf(-k * std::sin(nu), k * (el.eccentricity + std::cos(nu)), 0.0);
  const Mat3 R = (Eigen::AngleAxisd(el.raan, Vec3::UnitZ()) * Eigen::AngleAxisd(el.inclination, Vec3::UnitX()) *
                  Eigen::AngleAxisd(el.arg_perigee, Vec3::UnitZ()))
                     .toRotationMatrix();
  return {R * p_pf, R * v_pf};
}

OrbitalElements CartesianToElements(const CartesianState& s, double mu) {
  const Vec3 h = s.p_NB_N.cross(s.v_NB_N);
  const double r = s.p_NB_N.norm();
  const Vec3 e_vec = s.v_NB_N.cross(h) / mu - s.p_NB_N / r;
  const Vec3 n = Vec3::UnitZ().cross(h);
  OrbitalElements el{};
  const double energy = 0.5 * s.v_NB_N.squaredNorm() - mu / r;
  el.semi_major_axis = -mu / (2.0 * energy);
  el.eccentricity = e_vec.norm();
  el.inclination = std::acos(std::clamp(h.z() / h.norm(), -1.0, 1.0));
  el.raan = std::atan2(n.y(), n.x());
  if (el.raan < 0) el.raan += 2 * M_PI;
  const double nn = n.norm();
  if (el.eccentricity > 1e-12 && nn > 1e-12) {
    el.arg_perigee = std::atan2(h.normalized().dot(n.cross(e_vec)) / nn, n.dot(e_vec) / nn);
    el.true_anomaly = std::atan2(h.normalized().dot(e_vec.cross(s.p_NB_N)), e_vec.dot(s.p_NB_N));
  } else {
    el.arg_perigee = 0.0;   // circular: true anomaly is the argument of latitude
    const Vec3 ref = nn > 1e-12 ? Vec3(n / nn) : Vec3::UnitX();
    el.true_anomaly = std::atan2(h.normalized().dot(ref.cross(s.p_NB_N)), ref.dot(s.p_NB_N));
  }
  if (el.arg_perigee < 0) el.arg_perigee += 2 * M_PI;
  if (el.true_anomaly < 0) el.true_anomaly += 2 * M_PI;
  return el;
}

CartesianState KeplerPropagate(const CartesianState& s, double dt, double mu) {
  const OrbitalElements el = CartesianToElements(s, mu);
  const double e = el.eccentricity;
  const double a = el.semi_major_axis;
  const double n_mean = std::sqrt(mu / (a * a * a));
  const double E0 = 2.0 * std::atan(std::sqrt((1 - e) / (1 + e)) * std::tan(el.true_anomaly / 2));
  const double M0 = E0 - e * std::sin(E0);
  const double M = M0 + n_mean * dt;
  double E = M;
  for (int i = 0; i < 50; ++i) {
    const double dE = (E - e * std::sin(E) - M) / (1 - e * std::cos(E));
    E -= dE;
    if (std::abs(dE) < 1e-15) break;
  }
  OrbitalElements out = el;
  out.true_anomaly = 2.0 * std::atan2(std::sqrt(1 + e) * std::sin(E / 2), std::sqrt(1 - e) * std::cos(E / 2));
  return ElementsToCartesian(out, mu);
}

}  // namespace satsim::astro
