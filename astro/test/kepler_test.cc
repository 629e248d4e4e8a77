#include "satsim/astro/kepler.h"

#include <gtest/gtest.h>

#include <cmath>

#include "satsim/astro/constants.h"

using namespace satsim::astro;
using satsim::constants::kEgm96_Mu;

TEST(Kepler, ElementsRoundTrip) {
  const OrbitalElements el{26554e3, 0.72, 63.4 * M_PI / 180, 1.1, 270 * M_PI / 180, 0.7};
  const OrbitalElements back = CartesianToElements(ElementsToCartesian(el, kEgm96_Mu), kEgm96_Mu);
  EXPECT_NEAR(back.semi_major_axis, el.semi_major_axis, 1e-4);
  EXPECT_NEAR(back.eccentricity, el.eccentricity, 1e-12);
  EXPECT_NEAR(back.inclination, el.inclination, 1e-12);
  EXPECT_NEAR(back.raan, el.raan, 1e-12);
  EXPECT_NEAR(back.arg_perigee, el.arg_perigee, 1e-10);
  EXPECT_NEAR(back.true_anomaly, el.true_anomaly, 1e-10);
}

TEST(Kepler, CircularOrbitSpeedAndRadius) {
  const double a = 7098137.0;
  const CartesianState s = ElementsToCartesian({a, 0.0, 1.715, 0.3, 0.0, 0.2}, kEgm96_Mu);
  EXPECT_NEAR(s.p_NB_N.norm(), a, 1e-6);
  EXPECT_NEAR(s.v_NB_N.norm(), std::sqrt(kEgm96_Mu / a), 1e-9);
  EXPECT_NEAR(s.p_NB_N.dot(s.v_NB_N), 0.0, 1e-3);
}

TEST(Kepler, FullPeriodReturnsToStart) {
  const OrbitalElements el{26554e3, 0.72, 1.1, 0.4, 4.7, 0.1};
  const CartesianState s0 = ElementsToCartesian(el, kEgm96_Mu);
  const double period = 2 * M_PI * std::sqrt(std::pow(el.semi_major_axis, 3) / kEgm96_Mu);
  const CartesianState s1 = KeplerPropagate(s0, period, kEgm96_Mu);
  EXPECT_LT((s1.p_NB_N - s0.p_NB_N).norm(), 1e-3);
}
