#include "satsim/ground/sun_arcs.h"

#include <cmath>

namespace satsim::ground {

namespace {
constexpr double kTwoPi = 2 * M_PI;
double Wrap(double a) {   // [0, 2 pi)
  a = std::fmod(a, kTwoPi);
  return a < 0 ? a + kTwoPi : a;
}
Eigen::Matrix3d Rz(double a) {   // frame rotation about z: components in the rotated frame
  Eigen::Matrix3d m;
  m << std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1;
  return m;
}
Eigen::Matrix3d Rx(double a) {
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a);
  return m;
}
}  // namespace

std::string Name(CorrectionAttitude a) {
  switch (a) {
    case CorrectionAttitude::kYAlongTransversal: return "+Y";
    case CorrectionAttitude::kYAgainstTransversal: return "-Y";
    case CorrectionAttitude::kZAlongTransversal: return "+Z";
    default: return "-Z";
  }
}

Vec3 SunInOrbitPlaneFrame(const Vec3& u_sun_N, double raan, double inclination, double arg_perigee) {
  // S_A = M_z(w) M_x(i) M_z(Omega) S_N: the paper's M_Z'' M_X' M_Z X_S.
  return Rz(arg_perigee) * Rx(inclination) * Rz(raan) * u_sun_N.normalized();
}

SunAngles SunAnglesOf(const Vec3& u) {
  SunAngles s;
  s.S2 = std::asin(std::clamp(u.z(), -1.0, 1.0));
  const double c = std::sqrt(std::max(0.0, 1.0 - u.z() * u.z()));
  // The paper's S1 = +-acos(S_A[0] / sqrt(1 - S_A[2]^2)), + when S_A[1] >= 0: the same as atan2.
  s.S1 = c > 0 ? std::atan2(u.y(), u.x()) : 0.0;
  return s;
}

bool Arc::Contains(double nu) const {
  if (length >= kTwoPi) return true;
  return Wrap(nu - begin) <= length;
}

Eigen::Matrix3d BodyAxesA(CorrectionAttitude a, double nu) {
  const Vec3 r(std::cos(nu), std::sin(nu), 0), t(-std::sin(nu), std::cos(nu), 0);
  const Vec3 X = -r;
  Vec3 Y, Z;
  switch (a) {
    case CorrectionAttitude::kYAlongTransversal: Y = t; Z = X.cross(Y); break;
    case CorrectionAttitude::kYAgainstTransversal: Y = -t; Z = X.cross(Y); break;
    case CorrectionAttitude::kZAlongTransversal: Z = t; Y = Z.cross(X); break;
    default: Z = -t; Y = Z.cross(X); break;
  }
  Eigen::Matrix3d m;
  m.col(0) = X;
  m.col(1) = Y;
  m.col(2) = Z;
  return m;
}

bool LimitsHoldInBody(const Vec3& u_sun_B, const SunLimits& limits) {
  const Vec3 s = u_sun_B.normalized();
  const double sun_to_y = std::acos(std::clamp(s.y(), -1.0, 1.0));
  const double sun_to_xy_plane = std::asin(std::min(1.0, std::abs(s.z())));
  return sun_to_y <= M_PI / 2 - limits.delta && sun_to_xy_plane <= limits.psi;
}

bool LimitsHold(CorrectionAttitude a, const Vec3& u_sun_A, double nu, const SunLimits& limits) {
  // The Sun in body axes: its components along the body axes (the columns of BodyAxesA).
  return LimitsHoldInBody(BodyAxesA(a, nu).transpose() * u_sun_A.normalized(), limits);
}

std::vector<Arc> AllowedArcs(CorrectionAttitude a, const SunAngles& sun, const SunLimits& limits) {
  const double c2 = std::cos(sun.S2);
  const Arc whole{0, kTwoPi};
  if (a == CorrectionAttitude::kYAlongTransversal || a == CorrectionAttitude::kYAgainstTransversal) {
    if (std::abs(std::sin(sun.S2)) > std::sin(limits.psi)) return {};   // S.Z = sin S2 (sign aside)
    if (M_PI / 2 - std::abs(sun.S2) <= limits.delta) return {};         // Delta = pi/2: nowhere
    const double Delta = std::asin(std::sin(limits.delta) / c2);
    const double begin = a == CorrectionAttitude::kYAlongTransversal ? sun.S1 - M_PI + Delta : sun.S1 + Delta;
    return {Arc{Wrap(begin), M_PI - 2 * Delta}};
  }
  const double sy = a == CorrectionAttitude::kZAlongTransversal ? std::sin(sun.S2) : -std::sin(sun.S2);   // S.Y
  if (sy < std::sin(limits.delta)) return {};
  if (M_PI / 2 - std::abs(sun.S2) <= limits.psi) return {whole};   // Theta = pi
  const double Theta = std::asin(std::sin(limits.psi) / c2);
  return {Arc{Wrap(sun.S1 - Theta), 2 * Theta}, Arc{Wrap(sun.S1 + M_PI - Theta), 2 * Theta}};
}

std::vector<Arc> ScanAllowedArcs(CorrectionAttitude a, const Vec3& u_sun_A, const SunLimits& limits, double step) {
  const int n = static_cast<int>(std::ceil(kTwoPi / step));
  std::vector<bool> ok(n);
  for (int i = 0; i < n; ++i) ok[i] = LimitsHold(a, u_sun_A, i * step, limits);
  std::vector<Arc> arcs;
  int first_gap = -1;
  for (int i = 0; i < n; ++i) {
    if (!ok[i]) {
      first_gap = i;
      break;
    }
  }
  if (first_gap < 0) return {Arc{0, kTwoPi}};
  // Walk once around from the first forbidden point: every run of allowed points is an arc.
  for (int k = 1; k <= n; ++k) {
    const int i = (first_gap + k) % n;
    if (ok[i] && !ok[(i + n - 1) % n]) {
      int len = 0;
      while (ok[(i + len + 1) % n] && len < n) ++len;
      arcs.push_back(Arc{i * step, len * step});
    }
  }
  return arcs;
}

bool CoversWindow(const std::vector<Arc>& arcs, double center, double half_width) {
  for (const auto& a : arcs) {
    if (a.length >= kTwoPi) return true;
    if (Wrap(center - half_width - a.begin) + 2 * half_width <= a.length) return true;
  }
  return false;
}

std::string AttitudesCovering(const SunAngles& sun, const SunLimits& limits, double center, double half_width) {
  std::string out;
  for (CorrectionAttitude a : kAllCorrectionAttitudes) {
    if (CoversWindow(AllowedArcs(a, sun, limits), center, half_width)) out += (out.empty() ? "" : " ") + Name(a);
  }
  return out;
}

}  // namespace satsim::ground
