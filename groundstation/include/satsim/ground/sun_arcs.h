// Paper 002 (docs/ground.md): where on a highly elliptical orbit the orbit-correction attitude can be
// held without breaking the Sun limits. No DDS.
//
// Frames (docs/frames.md): N inertial; A the orbit-plane frame A of paper 002 (АСК): x from the Earth's
// centre to the perigee, z along the orbit normal (angular momentum), y = z x x. A point of the orbit
// is its true anomaly nu: radial r = (cos nu, sin nu, 0)_A, transversal t = (-sin nu, cos nu, 0)_A.
// The Sun in A: S_A = (cos S2 cos S1, cos S2 sin S1, sin S2): S2 its height over the orbit plane, S1
// its longitude in the plane from the perigee.
//
// Correction attitudes (the body axes parallel to the orbital frame, X at the Earth's centre, X = -r):
//   kYAlongTransversal    Y = +t, Z = X x Y = -n      kYAgainstTransversal  Y = -t, Z = +n
//   kZAlongTransversal    Z = +t, Y = Z x X = +n      kZAgainstTransversal  Z = -t, Y = -n
// Sun limits: angle(Sun, +Y) <= 90 deg - delta (delta = 0: the paper's "<= 90 deg"), and the angle
// between the Sun and the body X-Y plane <= psi (the paper: 30 deg).
//
// Analytic arcs (derived in docs/ground.md):
//   Y = +-t: S.Y = +-cos S2 sin(S1 - nu) >= sin delta  ->  nu in [S1 - pi + Delta, S1 - Delta] (+t)
//            or [S1 + Delta, S1 + pi - Delta] (-t), Delta = asin(sin delta / cos S2) (none when
//            pi/2 - |S2| <= delta); and |S.Z| = |sin S2| <= sin psi on the whole orbit or nowhere.
//   Z = +-t: |S.Z| = cos S2 |sin(S1 - nu)| <= sin psi  ->  nu within Theta of S1 or of S1 + pi,
//            Theta = asin(sin psi / cos S2) (the whole orbit when pi/2 - |S2| <= psi); and
//            S.Y = +-sin S2 >= sin delta on the whole orbit or nowhere.
#pragma once

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace satsim::ground {

using Vec3 = Eigen::Vector3d;

enum class CorrectionAttitude { kYAlongTransversal, kYAgainstTransversal, kZAlongTransversal, kZAgainstTransversal };
inline constexpr CorrectionAttitude kAllCorrectionAttitudes[] = {
    CorrectionAttitude::kYAlongTransversal, CorrectionAttitude::kYAgainstTransversal,
    CorrectionAttitude::kZAlongTransversal, CorrectionAttitude::kZAgainstTransversal};
std::string Name(CorrectionAttitude a);   // "+Y", "-Y", "+Z", "-Z" (the body axis along +t)

struct SunLimits {
  double delta = 0.0;              // [rad] angle(Sun, +Y) <= pi/2 - delta
  double psi = 30.0 * M_PI / 180;  // [rad] angle(Sun, body X-Y plane) <= psi
};

// The Sun's direction in A, from its direction in N and the orbit's RAAN, inclination, argument of perigee.
Vec3 SunInOrbitPlaneFrame(const Vec3& u_sun_N, double raan, double inclination, double arg_perigee);
struct SunAngles {
  double S1 = 0;   // [rad] longitude of the Sun's projection on the orbit plane, from the perigee, (-pi, pi]
  double S2 = 0;   // [rad] height of the Sun over the orbit plane, [-pi/2, pi/2]
};
SunAngles SunAnglesOf(const Vec3& u_sun_A);

// An arc of true anomaly [begin, begin + length], angles in radians; length 2 pi = the whole orbit.
struct Arc {
  double begin = 0;
  double length = 0;
  bool Contains(double nu) const;
};

// The body axes of an attitude at true anomaly nu, in A (columns X, Y, Z).
Eigen::Matrix3d BodyAxesA(CorrectionAttitude a, double nu);
// Brute force: do the Sun limits hold, from the axes themselves?
bool LimitsHold(CorrectionAttitude a, const Vec3& u_sun_A, double nu, const SunLimits& limits);
// The same limits from the Sun's direction in body axes (a true attitude, whatever built it).
bool LimitsHoldInBody(const Vec3& u_sun_B, const SunLimits& limits);
// The allowed arcs of an attitude, from the formulas above (empty: nowhere; one arc of 2 pi: everywhere).
std::vector<Arc> AllowedArcs(CorrectionAttitude a, const SunAngles& sun, const SunLimits& limits);
// The allowed arcs found by scanning nu in steps of `step` with LimitsHold (the cross-check).
std::vector<Arc> ScanAllowedArcs(CorrectionAttitude a, const Vec3& u_sun_A, const SunLimits& limits, double step);
// Whether every point of the window [center - half_width, center + half_width] is in one of the arcs.
bool CoversWindow(const std::vector<Arc>& arcs, double center, double half_width);
// The attitudes whose arcs cover that window, e.g. "+Y -Z" ("" when none).
std::string AttitudesCovering(const SunAngles& sun, const SunLimits& limits, double center, double half_width);

}  // namespace satsim::ground
