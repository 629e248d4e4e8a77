// Modified equinoctial elements: the conversions against the classical elements' definitions, the
// two-body motion against Kepler's, and the perturbed motion against the Cartesian (Cowell) propagator
// integrating the same force models. The speed and the long-arc accuracy are the benchmark's
// (satsim-bench-plant), not a test's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "satsim/astro/constants.h"
#include "satsim/astro/equinoctial.h"
#include "satsim/astro/kepler.h"

namespace satsim::astro {
namespace {

using constants::kEgm96_Mu;
constexpr double kDeg = M_PI / 180;

TEST(Equinoctial, ElementsAreTheirDefinitionsOfTheClassicalOnesAndConvertBack) {
  for (const OrbitalElements& el : {OrbitalElements{26554e3, 0.72, 63.4 * kDeg, 48 * kDeg, 270 * kDeg, 33 * kDeg},
                                    OrbitalElements{7098e3, 0.001, 98.3 * kDeg, 200 * kDeg, 10 * kDeg, 300 * kDeg},
                                    OrbitalElements{42164e3, 0.0002, 0.05 * kDeg, 75 * kDeg, 120 * kDeg, 5 * kDeg}}) {
    const CartesianState c = ElementsToCartesian(el, kEgm96_Mu);
    const EquinoctialElements e = CartesianToEquinoctial(c.p_NB_N, c.v_NB_N, kEgm96_Mu);
    const double lp = el.raan + el.arg_perigee;
    EXPECT_NEAR(e.p, el.semi_major_axis * (1 - el.eccentricity * el.eccentricity), 1e-6 * el.semi_major_axis);
    EXPECT_NEAR(e.f, el.eccentricity * std::cos(lp), 1e-10);
    EXPECT_NEAR(e.g, el.eccentricity * std::sin(lp), 1e-10);
    EXPECT_NEAR(e.h, std::tan(el.inclination / 2) * std::cos(el.raan), 1e-10);
    EXPECT_NEAR(e.k, std::tan(el.inclination / 2) * std::sin(el.raan), 1e-10);
    EXPECT_NEAR(std::remainder(e.L - (lp + el.true_anomaly), 2 * M_PI), 0, 1e-10);
    Vec3 r, v;
    EquinoctialToCartesian(e, kEgm96_Mu, &r, &v);
    EXPECT_LT((r - c.p_NB_N).norm(), 1e-6) << el.semi_major_axis;
    EXPECT_LT((v - c.v_NB_N).norm(), 1e-9) << el.semi_major_axis;
  }
}

TEST(Equinoctial, TwoBodyMotionIsKeplersOverTenRevolutionsOfAMolniyaOrbit) {
  const OrbitalElements el{26554e3, 0.72, 63.4 * kDeg, 0, 270 * kDeg, 0};
  const CartesianState c = ElementsToCartesian(el, kEgm96_Mu);
  const double period = 2 * M_PI * std::sqrt(std::pow(el.semi_major_axis, 3) / kEgm96_Mu);
  EquinoctialPropagator prop({0, false, false}, Epoch::FromIsoUtc("2026-01-01T00:00:00Z"), {c.p_NB_N, c.v_NB_N, 1500}, 1e-12);
  for (int n = 1; n <= 10; ++n) {
    const double t = n * period + 1234.5;
    prop.PropagateTo(t);
    const CartesianState k = KeplerPropagate(c, t, kEgm96_Mu);
    EXPECT_LT((prop.state().p_NB_N - k.p_NB_N).norm(), 1.0) << "revolution " << n;
  }
  // Five of the elements are constants of the two-body motion.
  const EquinoctialElements e0 = CartesianToEquinoctial(c.p_NB_N, c.v_NB_N, kEgm96_Mu);
  const EquinoctialElements e1 = CartesianToEquinoctial(prop.state().p_NB_N, prop.state().v_NB_N, kEgm96_Mu);
  EXPECT_NEAR(e1.p, e0.p, 1e-3);
  EXPECT_NEAR(e1.f, e0.f, 1e-11);
  EXPECT_NEAR(e1.h, e0.h, 1e-12);
}

TEST(Equinoctial, PerturbedMotionIsTheCartesianPropagatorsWithTheSameForces) {
  // J2..J6, Sun and Moon, 60 days of Molniya; and 5 days of a low orbit with drag and an hour of thrust.
  const Epoch epoch = Epoch::FromIsoUtc("2026-01-01T00:00:00Z");
  {
    const CartesianState c = ElementsToCartesian({26554e3, 0.72, 63.4 * kDeg, 0, 270 * kDeg, 0}, kEgm96_Mu);
    OrbitPropagator cowell({6, true, true}, epoch, {c.p_NB_N, c.v_NB_N, 1500}, {1e-13, 1e-6, 1e-9}, 0, false);
    EquinoctialPropagator mee({6, true, true}, epoch, {c.p_NB_N, c.v_NB_N, 1500}, 1e-13);
    OrbitPropagator cowell12({6, true, true}, epoch, {c.p_NB_N, c.v_NB_N, 1500}, {1e-12, 1e-5, 1e-8}, 0, false);
    EquinoctialPropagator mee12({6, true, true}, epoch, {c.p_NB_N, c.v_NB_N, 1500}, 1e-12);
    for (auto* p : {&cowell, &cowell12}) p->PropagateTo(60 * 86400.0);
    for (auto* p : {&mee, &mee12}) p->PropagateTo(60 * 86400.0);
    // Measured: the two forms at 1e-13 are 32 m apart, Cowell's own 1e-12 run 304 m from its 1e-13 run, the
    // equinoctial 1e-12 run 5.7 m from its 1e-13 run: the difference is the Cowell form's error.
    const double apart = (mee.state().p_NB_N - cowell.state().p_NB_N).norm();
    EXPECT_LT(apart, 100.0);
    EXPECT_LT(apart, (cowell12.state().p_NB_N - cowell.state().p_NB_N).norm());
    EXPECT_LT((mee12.state().p_NB_N - mee.state().p_NB_N).norm(), 20.0);
  }
  {
    OrbitForces f{2, true, true};
    f.drag = true;
    const CartesianState c = ElementsToCartesian({6678e3, 0.001, 51.6 * kDeg, 0, 0, 0}, kEgm96_Mu);
    OrbitPropagator cowell(f, epoch, {c.p_NB_N, c.v_NB_N, 500}, {1e-13, 1e-6, 1e-9}, 0, false);
    EquinoctialPropagator mee(f, epoch, {c.p_NB_N, c.v_NB_N, 500}, 1e-13);
    cowell.PropagateTo(86400.0);
    mee.PropagateTo(86400.0);
    const Vec3 thrust = 2.0 * cowell.state().v_NB_N.normalized();   // 2 N along the velocity for an hour
    cowell.SetThrust(thrust, 2.0 / (220 * 9.80665));
    mee.SetThrust(thrust, 2.0 / (220 * 9.80665));
    cowell.PropagateTo(90000.0);
    mee.PropagateTo(90000.0);
    cowell.SetThrust(Vec3::Zero(), 0);
    mee.SetThrust(Vec3::Zero(), 0);
    cowell.PropagateTo(5 * 86400.0);
    mee.PropagateTo(5 * 86400.0);
    EXPECT_LT((mee.state().p_NB_N - cowell.state().p_NB_N).norm(), 5.0);   // measured 1.3 m after 80 revolutions
    EXPECT_NEAR(mee.state().mass, cowell.state().mass, 1e-9);
    EXPECT_NEAR(mee.state().mass, 500 - 3600 * 2.0 / (220 * 9.80665), 1e-6);
  }
}

TEST(Equinoctial, AHyperbolicOrbitIsRefusedNamingWhy) {
  const CartesianState c = ElementsToCartesian({7000e3, 0.1, 0.5, 0, 0, 0}, kEgm96_Mu);
  try {
    EquinoctialPropagator({2}, Epoch::FromIsoUtc("2026-01-01T00:00:00Z"), {c.p_NB_N, 2 * c.v_NB_N, 100});
    ADD_FAILURE() << "a hyperbolic orbit was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not elliptic"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace satsim::astro
