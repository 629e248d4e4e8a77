#include "satsim/fsw/magnetic_control.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

using namespace satsim::fsw;

// The designed gains put the closed-loop poles where the prototype maps them (z = exp(s T_u)).
TEST(DigitalLaw, GainsPlaceThePrototypePoles) {
  for (double T : {4.0, 16.0, 32.0}) {
    const DigitalLawPrototype p;
    const DigitalLawGains g = DesignDigitalLaw(T, p);
    const std::complex<double> s(-p.damping * p.natural_frequency,
                                 p.natural_frequency * std::sqrt(1 - p.damping * p.damping));
    const std::complex<double> want[3] = {std::exp(s * T), std::conj(std::exp(s * T)),
                                          std::exp(-p.third_pole * T)};
    const Eigen::Vector3cd got = ClosedLoopPoles(g);
    for (const auto& w : want) {
      double best = 1e9;
      for (int i = 0; i < 3; ++i) best = std::min(best, std::abs(got[i] - w));
      EXPECT_LT(best, 1e-9) << "T_u = " << T;
    }
    EXPECT_LT(g.k_c, 0.0) << "a lead filter needs k_c < 0";
  }
}

// Closed loop with a ZOH double integrator J phi'' = M (exact discretization): from 0.1 rad the error
// decays like the prototype: within 4 times its envelope 0.1 e^{-zeta w_n t} (the lead's zero adds
// overshoot) after 4 time constants 1/(zeta w_n), within 10 times it after 8.
TEST(DigitalLaw, ClosedLoopWithADoubleIntegratorConverges) {
  const double T = 16, J = 800;
  const DigitalLawPrototype p;
  DigitalLaw law(DesignDigitalLaw(T, p));
  double phi = 0.1, w = 0;
  double peak_late = 0;
  const int n = static_cast<int>(std::ceil(8.0 / (p.damping * p.natural_frequency) / T));
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d M = law.Update(Eigen::Vector3d(-phi, 0, 0), Eigen::Matrix3d::Identity() * J);
    const double a = M.x() / J;
    phi += w * T + 0.5 * a * T * T;
    w += a * T;
    if (k * T > 4.0 / (p.damping * p.natural_frequency)) peak_late = std::max(peak_late, std::abs(phi));
  }
  EXPECT_LT(peak_late, 0.1 * 4 * std::exp(-4.0));
  EXPECT_LT(std::abs(phi), 0.1 * 10 * std::exp(-8.0));   // the envelope e^{-zeta w_n t} with margin for the overshoot
}

TEST(EconomicalDipole, TorqueIsTheNormalPartOfTheRequest) {
  const Eigen::Vector3d B(20e-6, -10e-6, 30e-6), M(1e-4, 2e-4, -0.5e-4);
  const MtbDecision d = EconomicalDipole(M, B, 16, 50);
  ASSERT_TRUE(d.on);
  const Eigen::Vector3d b = B.normalized();
  const Eigen::Vector3d M_normal = M - b * b.dot(M);
  EXPECT_LT((d.m_cmd_B.cross(B) - M_normal).norm(), 1e-15);   // tau = L x B
  EXPECT_NEAR(d.m_cmd_B.dot(B), 0.0, 1e-15);                  // no dipole wasted along B
}

TEST(EconomicalDipole, SkipsWhenTheRequestLiesAlongTheField) {
  const Eigen::Vector3d B(0, 0, 40e-6);
  const Eigen::Vector3d along = Eigen::Vector3d(0.1, 0, 1.0) * 1e-4;   // 5.7 deg from b: 0.995 > 0.7
  EXPECT_FALSE(EconomicalDipole(along, B, 16, 50).on);
  const Eigen::Vector3d oblique = Eigen::Vector3d(1.0, 0, 1.0) * 1e-4;   // 45 deg: 0.707 > 0.7
  EXPECT_FALSE(EconomicalDipole(oblique, B, 16, 50).on);
  const Eigen::Vector3d ok = Eigen::Vector3d(1.05, 0, 1.0) * 1e-4;     // 0.69 < 0.7
  EXPECT_TRUE(EconomicalDipole(ok, B, 16, 50).on);
}

TEST(EconomicalDipole, PerAxisLimitKeepsTheDirection) {
  const Eigen::Vector3d B(30e-6, 0, 0), M(0, 0.1, 0.05);   // asks for thousands of A m^2
  const MtbDecision d = EconomicalDipole(M, B, 16, 50);
  ASSERT_TRUE(d.on);
  EXPECT_TRUE(d.limited);
  EXPECT_NEAR(d.m_cmd_B.cwiseAbs().maxCoeff(), 50.0, 1e-9);
  const Eigen::Vector3d tau = d.m_cmd_B.cross(B);
  EXPECT_LT((tau.normalized() - M.normalized()).norm(), 1e-12);
}
