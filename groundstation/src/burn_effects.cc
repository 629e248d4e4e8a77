#include "satsim/astro/constants.h"
#include "satsim//ground/burn_effects.h"

#include <cmath>
#include <stdexcept>

namespace satsim::ground {

namespace {
using constants::kStandardGravity;
}

ImpulseEffect TransversalImpulseEffect(const astro::OrbitalElements& el, double nu, double dv_T, double mu) {
  const double a = el.semi_major_axis, e = el.eccentricity;
  const double p = a * (1 - e * e), h = std::sqrt(mu * p), r = p / (1 + e * std::cos(nu));
  ImpulseEffect out;
  out.da = 2 * a * a * p / (h * r) * dv_T;
  out.de = ((p + r) * std::cos(nu) + r * e) / h * dv_T;
  out.dr_perigee = (1 - e) * out.da - a * out.de;
  const double period = 2 * M_PI * std::sqrt(a * a * a / mu);
  out.dperiod = 1.5 * period * out.da / a;
  return out;
}

BurnCost BurnCostOf(double dv, double thrust, double isp, double m0) {
  if (!(thrust > 0) || !(isp > 0) || !(m0 > 0)) throw std::invalid_argument("BurnCostOf: thrust, isp and mass must be > 0");
  const double ve = isp * kStandardGravity;
  const double propellant = m0 * (1 - std::exp(-std::abs(dv) / ve));
  return {propellant * ve / thrust, propellant};   // mass flow = F / ve
}

}  // namespace satsim::ground
