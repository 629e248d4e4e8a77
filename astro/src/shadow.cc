#include "satsim/astro/shadow.h"

#include <algorithm>
#include <cmath>

#include "satsim/astro/constants.h"

namespace satsim::astro {

double SunlitFraction(const Vec3& p, const Vec3& s, ShadowModel model) {
  const double re = constants::kWgs84_Re;
  if (model == ShadowModel::kCylindrical) {
    const Vec3 u = s.normalized();
    const double along = p.dot(u);
    return (along < 0 && (p - along * u).norm() < re) ? 0.0 : 1.0;
  }
  const Vec3 to_sun = s - p;
  const double a = std::asin(constants::kIau2015_SunRadius / to_sun.norm());
  const double b = std::asin(std::min(1.0, re / p.norm()));
  const double c = std::acos(std::clamp(-p.dot(to_sun) / (p.norm() * to_sun.norm()), -1.0, 1.0));
  if (c >= a + b) return 1.0;
  if (c <= b - a) return 0.0;
  if (c < a - b) return 1.0 - (b * b) / (a * a);
  const double x = (c * c + a * a - b * b) / (2 * c);
  const double y = std::sqrt(std::max(a * a - x * x, 0.0));
  const double overlap = a * a * std::acos(std::clamp(x / a, -1.0, 1.0)) +
                         b * b * std::acos(std::clamp((c - x) / b, -1.0, 1.0)) - c * y;
  return std::clamp(1.0 - overlap / (constants::kPi * a * a), 0.0, 1.0);
}

double ShadowBoundary(const Vec3& p, const Vec3& s, ShadowModel model) {
  const double re = constants::kWgs84_Re;
  if (model == ShadowModel::kCylindrical) {
    const Vec3 u = s.normalized();
    const double along = p.dot(u);
    // Distance from the shadow axis minus R_E on the night side; on the day side continue with the
    // distance from the Earth's centre minus R_E (equal at along = 0), always positive there.
    return along < 0 ? (p - along * u).norm() - re : p.norm() - re;
  }
  const Vec3 to_sun = s - p;
  const double a = std::asin(constants::kIau2015_SunRadius / to_sun.norm());
  const double b = std::asin(std::min(1.0, re / p.norm()));
  const double c = std::acos(std::clamp(-p.dot(to_sun) / (p.norm() * to_sun.norm()), -1.0, 1.0));
  return c - (a + b);   // penumbra boundary
}

}  // namespace satsim::astro
