// The CVODE wrapper (ode.h): an exponential against its closed form, and an interval too short for CVODE to
// start in (two steps of a long run a rounding apart) taken by the fallback step instead of failing.
#include <gtest/gtest.h>

#include <cmath>

#include "satsim/astro/ode.h"

using satsim::astro::OdeSolver;

namespace {
OdeSolver Exponential(double rate) {
  OdeSolver::Options o;
  o.abs_tol = {1e-14};
  return OdeSolver(1, [rate](double, const double* y, double* yd) { yd[0] = rate * y[0]; }, o);
}
}  // namespace

TEST(OdeSolver, IntegratesAnExponentialToItsClosedForm) {
  OdeSolver s = Exponential(-1e-3);
  double y = 1;
  s.Reset(0, &y);
  s.Advance(1000, &y);
  EXPECT_NEAR(y, std::exp(-1.0), 1e-9);
}

TEST(OdeSolver, AnIntervalTooShortForCvodeAfterARestartIsStillIntegrated) {
  // At t = 3e7 s (a year), 4 ns is below CVODE's start-up resolution (~2 ulp of t): flag CV_TOO_CLOSE.
  OdeSolver s = Exponential(1.0);
  double y = 1;
  const double t0 = 3e7, h = 4e-9;
  s.Reset(t0, &y);
  ASSERT_NO_THROW(s.Advance(t0 + h, &y));
  EXPECT_DOUBLE_EQ(s.time(), t0 + h);
  const double dt = (t0 + h) - t0;   // the interval as doubles represent it
  EXPECT_NEAR(y - 1, dt, 1e-16);    // y' = y: y grew by the interval (to first order; e^dt - 1 - dt ~ 1e-17)
  EXPECT_GT(y, 1.0);
  // And the integration goes on normally from there: e^(t - t0) after 10 s.
  s.Advance(t0 + 10, &y);
  EXPECT_NEAR(y, std::exp((t0 + 10) - t0), 1e-7 * std::exp(10.0));
}
