#include "satsim/astro/shadow.h"

#include <algorithm>
#include <cmath>

#include "satsim/astro/constants.h"

namespace satsim::astro {

double SunlitFraction(const Vec3& p_N, const Vec3& s_N, ShadowModel model) {
  const double re = constants::kWgs84_Re;
  if (model == ShadowModel::kCylindrical) {
    const Vec3 u = s_N.normalized();
    const double along = p_N.dot(u);
    return (along < 0 && (p_N - along * u).norm() < re) ? 0.0 : 1.0;
  }
  const Vec3 to_sun = s_N - p_N;
  const double a = std::asin(constants::kIau2015_SunRadius / to_sun.norm());
  const double b = std::asin(std::min(1.0, re / p_N.norm()));
  const double c = std::acos(std::clamp(-p_N.dot(to_sun) / (p_N.norm() * to_sun.norm()), -1.0, 1.0));
  if (c >= a + b) return 1.0;
  if (c <= b - a) return 0.0;
  if (c < a - b) return 1.0 - (b * b) / (a * a);
  const double x = (c * c + a * a - b * b) / (2 * c);
  const double y = std::sqrt(std::max(a * a - x * x, 0.0));
  const double overlap = a * a * std::acos(std::clamp(x / a, -1.0, 1.0)) +
                         b * b * std::acos(std::clamp((c - x) / b, -1.0, 1.0)) - c * y;
  return std::clamp(1.0 - overlap / (constants::kPi * a * a), 0.0, 1.0);
}

double ShadowBoundary(const Vec3& p_N, const Vec3& s_N, ShadowModel model) {
  const double re = constants::kWgs84_Re;
  if (model == ShadowModel::kCylindrical) {
    const Vec3 u = s_N.normalized();
    const double along = p_N.dot(u);
    // Distance from the shadow axis minus R_E on the night side; on the day side continue with the
    // distance from the Earth's centre minus R_E (equal at along = 0), always positive there.
    return along < 0 ? (p_N - along * u).norm() - re : p_N.norm() - re;
  }
  const Vec3 to_sun = s_N - p_N;
  const double a = std::asin(constants::kIau2015_SunRadius / to_sun.norm());
  const double b = std::asin(std::min(1.0, re / p_N.norm()));
  const double c = std::acos(std::clamp(-p_N.dot(to_sun) / (p_N.norm() * to_sun.norm()), -1.0, 1.0));
  return c - (a + b);   // penumbra boundary
}

}  // namespace satsim::astro
