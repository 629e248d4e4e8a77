#include "satsim/fsw/cmg_steering.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace satsim::fsw {

CmgGeometry CmgGeometry::FromAngles(const Gimbals& a) {
  CmgGeometry g;
  g.y1 = -std::sin(a[0]);
  g.z1 = std::cos(a[0]);
  g.y2 = -std::sin(a[1]);
  g.z2 = std::cos(a[1]);
  g.x3 = -std::sin(a[2]);
  g.z3 = -std::cos(a[2]);
  g.x4 = -std::sin(a[3]);
  g.z4 = -std::cos(a[3]);
  return g;
}

Eigen::Matrix<double, 3, 4> CmgGeometry::B() const {
  Eigen::Matrix<double, 3, 4> b;
  b << 0, 0, z3, z4, -z1, -z2, 0, 0, y1, y2, -x3, -x4;
  return b;
}

double CmgGeometry::Psi() const {
  const double p1 = Pair1Parallel(), p2 = Pair2Parallel();
  return (z3 * z3 + z4 * z4) * p1 * p1 + (z1 * z1 + z2 * z2) * p2 * p2;
}

DeltaRange FeasibleDelta(const Eigen::Vector3d& H) {
  DeltaRange r;
  const double sy = 4 - H.y() * H.y(), sx = 4 - H.x() * H.x();
  if (sy < 0 || sx < 0) return {1, 0};
  const double p1 = -H.z() + 2 * std::sqrt(sy), p2 = -H.z() - 2 * std::sqrt(sy);
  const double p3 = H.z() + 2 * std::sqrt(sx), p4 = H.z() - 2 * std::sqrt(sx);
  r.a = std::max(p2, p4);
  r.b = std::min(p1, p3);
  return r;
}

std::optional<Gimbals> Distribute(const Eigen::Vector3d& H, double Delta) {
  const double h12 = (H.z() + Delta) / 2, h34 = (H.z() - Delta) / 2;
  const double n1 = H.y() * H.y() + h12 * h12, n2 = H.x() * H.x() + h34 * h34;
  const double r1 = 4 - n1, r2 = 4 - n2;
  if (r1 < -1e-12 || r2 < -1e-12 || n1 <= 0 || n2 <= 0) return std::nullopt;
  const double a1 = std::sqrt(std::max(r1, 0.0) / n1), a2 = std::sqrt(std::max(r2, 0.0) / n2);
  const double y1 = (H.y() + h12 * a1) / 2, y2 = (H.y() - h12 * a1) / 2;
  const double z1 = (h12 - H.y() * a1) / 2, z2 = (h12 + H.y() * a1) / 2;
  const double x3 = (H.x() + h34 * a2) / 2, x4 = (H.x() - h34 * a2) / 2;
  const double z3 = (h34 - H.x() * a2) / 2, z4 = (h34 + H.x() * a2) / 2;
  return Gimbals(std::atan2(-y1, z1), std::atan2(-y2, z2), std::atan2(-x3, -z3), std::atan2(-x4, -z4));
}

double PsiOfDelta(const Eigen::Vector3d& H, double Delta) {
  const auto a = Distribute(H, Delta);
  return a ? CmgGeometry::FromAngles(*a).Psi() : std::numeric_limits<double>::quiet_NaN();
}

OptimalConfiguration OptimizeDelta(const Eigen::Vector3d& H, double step, double tol, double prefer) {
  OptimalConfiguration out;
  const DeltaRange r = FeasibleDelta(H);
  if (!r.valid()) return out;
  const int n = std::max(2, static_cast<int>(std::ceil((r.b - r.a) / step)));
  std::vector<double> grid(n + 1);
  double top = -1;
  for (int i = 0; i <= n; ++i) {
    grid[i] = PsiOfDelta(H, r.a + (r.b - r.a) * i / n);
    ++out.evaluations;
    if (std::isfinite(grid[i])) top = std::max(top, grid[i]);
  }
  if (top < 0) return out;
  int best = -1;
  for (int i = 0; i <= n; ++i) {
    if (!(std::isfinite(grid[i]) && grid[i] >= top * (1 - 1e-6))) continue;
    const double d = r.a + (r.b - r.a) * i / n;
    if (best < 0 || std::abs(d - prefer) < std::abs(r.a + (r.b - r.a) * best / n - prefer)) best = i;
  }
  const double best_psi = grid[best];
  double lo = r.a + (r.b - r.a) * std::max(0, best - 1) / n, hi = r.a + (r.b - r.a) * std::min(n, best + 1) / n;
  const double phi = (std::sqrt(5.0) - 1) / 2;
  double c = hi - phi * (hi - lo), d = lo + phi * (hi - lo);
  double fc = PsiOfDelta(H, c), fd = PsiOfDelta(H, d);
  out.evaluations += 2;
  while (hi - lo > tol) {
    if (fc > fd) {
      hi = d;
      d = c;
      fd = fc;
      c = hi - phi * (hi - lo);
      fc = PsiOfDelta(H, c);
    } else {
      lo = c;
      c = d;
      fc = fd;
      d = lo + phi * (hi - lo);
      fd = PsiOfDelta(H, d);
    }
    ++out.evaluations;
  }
  out.delta0 = (lo + hi) / 2;
  out.psi0 = PsiOfDelta(H, out.delta0);
  if (!(out.psi0 >= best_psi)) {
    out.delta0 = r.a + (r.b - r.a) * best / n;
    out.psi0 = best_psi;
  }
  return out;
}

namespace {
// B u = m with unit `skip` held at zero (the singular cases).
Gimbals SolveWithout(const Eigen::Matrix<double, 3, 4>& B, const Eigen::Vector3d& m, int skip) {
  Eigen::Matrix3d A;
  int col = 0;
  std::array<int, 3> idx{};
  for (int j = 0; j < 4; ++j) {
    if (j == skip) continue;
    A.col(col) = B.col(j);
    idx[col++] = j;
  }
  const Eigen::Vector3d x = A.completeOrthogonalDecomposition().solve(m);
  Gimbals u = Gimbals::Zero();
  for (int k = 0; k < 3; ++k) u[idx[k]] = x[k];
  return u;
}
}  // namespace

SteeringResult Steer(const Gimbals& a, const Eigen::Vector3d& M, double h0, const SteeringConfig& c) {
  SteeringResult r;
  const CmgGeometry g = CmgGeometry::FromAngles(a);
  const Eigen::Matrix<double, 3, 4> B = g.B();
  const Eigen::Vector3d m = -M / h0;
  switch (c.law) {
    case SteeringLaw::kPseudoInverse:
      r.u = B.transpose() * (B * B.transpose()).completeOrthogonalDecomposition().solve(m);
      break;
    case SteeringLaw::kSingularityRobust: {
      const double lambda = c.sr_lambda0 * std::exp(-c.sr_mu * g.Psi());
      r.u = B.transpose() * (B * B.transpose() + lambda * Eigen::Matrix3d::Identity()).ldlt().solve(m);
      break;
    }
    case SteeringLaw::kNullMotion: {
      const bool s1 = std::abs(g.Pair1Parallel()) < c.singular_threshold;
      const bool s2 = std::abs(g.Pair2Parallel()) < c.singular_threshold;
      if (s1 && s2) {
        r.singular_case = 20;   // both pairs parallel: Psi = 0; the robust inverse keeps going
        const double lambda = c.sr_lambda0;
        r.u = B.transpose() * (B * B.transpose() + lambda * Eigen::Matrix3d::Identity()).ldlt().solve(m);
      } else if (s1) {
        r.singular_case = 21;
        r.u = SolveWithout(B, m, 1);
      } else if (s2) {
        r.singular_case = 22;
        r.u = SolveWithout(B, m, 3);
      } else {
        Eigen::Matrix4d Omega;
        Omega.topRows<3>() = B;
        Omega.row(3) = g.Xi().transpose();
        Eigen::Vector4d b;
        b << m, -c.k_null * (g.Delta() - c.delta0);
        r.u = Omega.fullPivLu().solve(b);
      }
      break;
    }
  }
  const double peak = r.u.cwiseAbs().maxCoeff();
  if (peak > c.max_rate) {
    r.scale = c.max_rate / peak;
    r.u *= r.scale;
    r.limited = true;
  }
  return r;
}

Gimbals PrintedCase21(const CmgGeometry& g, const Eigen::Vector3d& M) {
  const double uD = 2 * (g.y1 / g.z1) * M.y() + M.z();
  Gimbals u;
  u[0] = M.y() * g.z1 + 0.5 * (uD - M.z()) * g.y1;
  u[1] = 0;
  Eigen::Matrix2d A;
  A << g.x3, g.x4, g.z3, g.z4;
  const Eigen::Vector2d v = A.inverse() * Eigen::Vector2d(uD / 2 + M.z() / 2, -M.x());
  u[2] = v[0];
  u[3] = v[1];
  return u;
}

Gimbals PrintedCase22(const CmgGeometry& g, const Eigen::Vector3d& M) {
  const double uD = -2 * (g.x3 / g.z3) * M.x() - M.z();
  Eigen::Matrix2d A;
  A << g.y1, g.y2, g.z1, g.z2;
  const Eigen::Vector2d v = A.inverse() * Eigen::Vector2d(uD / 2 + M.z() / 2, M.y());
  return Gimbals(v[0], v[1], M.x() * g.z3 + 0.5 * (uD + M.z()) * g.x3, 0);
}

Gimbals CorrectedCase22(const CmgGeometry& g, const Eigen::Vector3d& M) {
  const double uD = -2 * (g.x3 / g.z3) * M.x() - M.z();
  Eigen::Matrix2d A;
  A << g.y1, g.y2, g.z1, g.z2;
  const Eigen::Vector2d v = A.inverse() * Eigen::Vector2d(uD / 2 - M.z() / 2, M.y());
  return Gimbals(v[0], v[1], -M.x() * g.z3 + 0.5 * (uD + M.z()) * g.x3, 0);
}

}  // namespace satsim::fsw
