// Gauss's equations for a transversal burn against the propagator: a finite low-thrust burn at the
// apogee of a Molniya orbit (point-mass gravity, so osculating elements are exact) moves the perigee and
// the period as predicted; a burn at the perigee leaves the perigee where it was.
#include <gtest/gtest.h>

#include <cmath>

#include "satsim/ground/burn_effects.h"
#include "satsim/astro/constants.h"
#include "satsim/astro/orbit_propagator.h"

using namespace satsim;
using namespace satsim::ground;

namespace {
using satsim::constants::kDeg;
constexpr double kMu = constants::kEgm96_Mu;

struct BurnResult {
  astro::OrbitalElements before, after;
  double dv;   // [m/s] delivered
};

// Burns F [N] along the transversal (re-aimed every 10 s) for `duration` centred on true anomaly nu_c.
BurnResult FiniteBurn(double nu_c, double thrust, double duration) {
  const astro::OrbitalElements el{26554e3, 0.72, 63.4 * kDeg, 0.0, 270 * kDeg, nu_c};
  const astro::CartesianState c = astro::ElementsToCartesian(el, kMu);
  // Start half a burn earlier: propagate the Keplerian orbit back.
  const astro::CartesianState start = astro::KeplerPropagate(c, -duration / 2, kMu);
  const double mass = 1500;
  astro::OrbitPropagator prop({0, false, false}, astro::Epoch::FromIsoUtc("2026-01-01T00:00:00Z"),
                              {start.p_NB_N, start.v_NB_N, mass}, {1e-12, 1e-5, 1e-8}, 0.0, false);
  BurnResult r;
  r.before = astro::CartesianToElements({start.p_NB_N, start.v_NB_N}, kMu);
  const double dt = 10;
  for (double t = 0; t < duration - 1e-9; t += dt) {
    const auto& s = prop.state();
    const astro::Vec3 h = s.p_NB_N.cross(s.v_NB_N);
    const astro::Vec3 t_hat = h.cross(s.p_NB_N).normalized();   // in the plane, normal to r, along the motion
    prop.SetThrust(thrust * t_hat, 0.0);
    prop.PropagateTo(std::min(t + dt, duration));
  }
  prop.SetThrust(astro::Vec3::Zero(), 0.0);
  r.after = astro::CartesianToElements({prop.state().p_NB_N, prop.state().v_NB_N}, kMu);
  r.dv = thrust / mass * duration;
  return r;
}

double PerigeeRadius(const astro::OrbitalElements& e) { return e.semi_major_axis * (1 - e.eccentricity); }
double Period(const astro::OrbitalElements& e) { return 2 * M_PI * std::sqrt(std::pow(e.semi_major_axis, 3) / kMu); }
}  // namespace

TEST(BurnEffects, ApogeeBurnMovesThePerigeeAsGaussSays) {
  const BurnResult r = FiniteBurn(M_PI, 1.0, 1500.0);   // 1 N on 1,500 kg for 25 min: 1 m/s
  const ImpulseEffect predicted = TransversalImpulseEffect(r.before, M_PI, r.dv, kMu);
  const double dr_p = PerigeeRadius(r.after) - PerigeeRadius(r.before);
  EXPECT_NEAR(predicted.dr_perigee, 11.06e3, 0.05e3);                 // ~11 km per m/s on this orbit
  EXPECT_NEAR(dr_p, predicted.dr_perigee, 0.01 * predicted.dr_perigee);
  EXPECT_NEAR(Period(r.after) - Period(r.before), predicted.dperiod, 0.01 * std::abs(predicted.dperiod));
  // The closed form at the apogee: 4 a^2 (1 - e) / h.
  const double a = r.before.semi_major_axis, e = r.before.eccentricity;
  EXPECT_NEAR(predicted.dr_perigee, 4 * a * a * (1 - e) / std::sqrt(kMu * a * (1 - e * e)) * r.dv, 1e-6);
  // A retrograde burn lowers it by as much.
  EXPECT_NEAR(TransversalImpulseEffect(r.before, M_PI, -r.dv, kMu).dr_perigee, -predicted.dr_perigee, 1e-9);
}

TEST(BurnEffects, PerigeeBurnChangesThePeriodNotThePerigee) {
  const BurnResult r = FiniteBurn(0.0, 1.0, 300.0);   // 0.2 m/s at the perigee
  const ImpulseEffect predicted = TransversalImpulseEffect(r.before, 0.0, r.dv, kMu);
  EXPECT_NEAR(predicted.dr_perigee, 0.0, 1e-6);
  EXPECT_LT(std::abs(PerigeeRadius(r.after) - PerigeeRadius(r.before)), 5.0);   // [m]: second order only
  EXPECT_NEAR(Period(r.after) - Period(r.before), predicted.dperiod, 0.01 * std::abs(predicted.dperiod));
  // The closed form at the perigee: dT = 3 T a v_p dv / mu (~83 s per m/s on this orbit).
  const double a = r.before.semi_major_axis, rp = PerigeeRadius(r.before);
  const double v_p = std::sqrt(kMu * (2 / rp - 1 / a));
  EXPECT_NEAR(predicted.dperiod, 3 * Period(r.before) * a * v_p / kMu * r.dv, 1e-6);
  EXPECT_NEAR(predicted.dperiod / r.dv, 82.7, 0.5);
}

TEST(BurnEffects, RocketEquation) {
  const double ve = 220 * constants::kStandardGravity;
  const BurnCost c = BurnCostOf(10.0, 1.0, 220.0, 1500.0);
  EXPECT_NEAR(c.propellant, 1500 * (1 - std::exp(-10 / ve)), 1e-9);
  EXPECT_NEAR(c.propellant, 1500 * 10 / ve, 0.01 * c.propellant);   // small dv: m dv / ve
  EXPECT_NEAR(c.duration, c.propellant * ve / 1.0, 1e-6);
  EXPECT_THROW(BurnCostOf(1, 0, 220, 1500), std::invalid_argument);
}
