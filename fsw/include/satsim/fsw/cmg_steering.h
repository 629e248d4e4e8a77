// Paper 001: the minimally redundant system of four single-gimbal CMGs in two coplanar pairs (docs/cmg.md).
//   pair 1 (units 1, 2): gimbal axes along body x, g_i = h_i/h0 = (0, -sin a_i, cos a_i)
//   pair 2 (units 3, 4): gimbal axes along body y, g_i = (-sin a_i, 0, -cos a_i)
//   H = h0 (x3 + x4, y1 + y2, z1 + z2 + z3 + z4),  dH/dt = h0 B(a) u,  u = da/dt,
//   B = [[0, 0, z3, z4], [-z1, -z2, 0, 0], [y1, y2, -x3, -x4]],  Psi = det(B B^T) (eq. 14),
//   Delta = h12 - h34 = z1 + z2 - z3 - z4,  dDelta/dt = xi . u,  xi = (y1, y2, x3, x4).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <optional>
#include <string>

namespace satsim::fsw {

using Gimbals = Eigen::Vector4d;   // [rad] a_1..a_4, or rates [rad/s]

struct CmgGeometry {
  double y1, z1, y2, z2, x3, z3, x4, z4;   // components of the unit momenta g_i
  static CmgGeometry FromAngles(const Gimbals& a);
  Eigen::Vector3d H() const { return {x3 + x4, y1 + y2, z1 + z2 + z3 + z4}; }   // [-] H / h0
  double Delta() const { return z1 + z2 - z3 - z4; }
  Eigen::Matrix<double, 3, 4> B() const;
  Eigen::Vector4d Xi() const { return {y1, y2, x3, x4}; }
  double Psi() const;                      // det(B B^T), by eq. (14)
  double Pair1Parallel() const { return z1 * y2 - y1 * z2; }   // 0: g1 || g2
  double Pair2Parallel() const { return z3 * x4 - x3 * z4; }   // 0: g3 || g4
};

// The distribution (12)-(13): gimbal angles that give the momentum H_h0 = H/h0 with the split Delta.
// Empty when Delta is outside [a, b] (eq. below (13)) or the momentum is out of reach.
struct DeltaRange {
  double a = 0, b = 0;
  bool valid() const { return a <= b; }
};
DeltaRange FeasibleDelta(const Eigen::Vector3d& H_h0);
std::optional<Gimbals> Distribute(const Eigen::Vector3d& H_h0, double Delta);
// Psi of the distribution (NaN when infeasible).
double PsiOfDelta(const Eigen::Vector3d& H_h0, double Delta);

// The optimal configuration: scan [a, b] with step h, take the best grid point and refine it
// (golden-section search on the bracketing cells). Psi is even in Delta when H = 0, so two optima can
// be equally good: among grid points within 1e-6 (relative) of the best, the one nearest `prefer` (the
// present Delta: the least null motion) is refined.
struct OptimalConfiguration {
  double delta0 = 0, psi0 = 0;
  int evaluations = 0;
};
OptimalConfiguration OptimizeDelta(const Eigen::Vector3d& H_h0, double step = 0.01, double tol = 1e-9,
                                   double prefer = 1e9);

// Steering: the gimbal rates for a required torque M (dH/dt = -M).
enum class SteeringLaw {
  kNullMotion,      // the paper: Omega u = (-M/h0; -k (Delta - Delta0)), singular cases (21)-(22)
  kPseudoInverse,   // Moore-Penrose: u = B^T (B B^T)^-1 (-M/h0)
  kSingularityRobust,   // u = B^T (B B^T + lambda I)^-1 (-M/h0), lambda = lambda0 exp(-mu Psi)
};
struct SteeringConfig {
  SteeringLaw law = SteeringLaw::kNullMotion;
  double k_null = 1.0;           // [1/s] null-motion gain k
  double delta0 = 0;             // target split (from OptimizeDelta)
  double max_rate = 1.0;         // [rad/s] gimbal-rate limit: the whole vector is scaled to respect it
  double singular_threshold = 1e-3;   // |z1 y2 - y1 z2| (or pair 2's) below it: cases (21) / (22)
  double sr_lambda0 = 0.01, sr_mu = 10.0;
};
struct SteeringResult {
  Gimbals u = Gimbals::Zero();   // [rad/s]
  int singular_case = 0;         // 0 regular, 21, 22, 20 (both pairs parallel: uncontrollable)
  bool limited = false;
  double scale = 1.0;            // applied rate-limit scale
};
SteeringResult Steer(const Gimbals& a, const Eigen::Vector3d& M, double h0, const SteeringConfig& c);

// The singular-case formulas, for tests and docs: the paper's as printed, and the corrected (22).
Gimbals PrintedCase21(const CmgGeometry& g, const Eigen::Vector3d& M_h0);
Gimbals PrintedCase22(const CmgGeometry& g, const Eigen::Vector3d& M_h0);
Gimbals CorrectedCase22(const CmgGeometry& g, const Eigen::Vector3d& M_h0);

}  // namespace satsim::fsw
