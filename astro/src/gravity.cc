#include "satsim/astro/gravity.h"

#include <stdexcept>

#include "satsim/astro/constants.h"

namespace satsim::astro {

Vec3 ZonalGravity(const Vec3& p, double mu, int max_degree) {
  using namespace constants;
  if (max_degree > 6) throw std::invalid_argument("ZonalGravity: degree above 6 is not implemented");
  static constexpr double kJ[7] = {0, 0, kEgm96_J2, kEgm96_J3, kEgm96_J4, kEgm96_J5, kEgm96_J6};
  const double r2 = p.squaredNorm();
  const double r = std::sqrt(r2);
  const Vec3 r_hat = p / r;
  Vec3 a = -mu / r2 * r_hat;
  if (max_degree < 2) return a;
  const double u = r_hat.z();
  const Vec3 z_perp = Vec3::UnitZ() - u * r_hat;
  // Legendre P_n(u) and P_n'(u) by recursion.
  double P[7], dP[7];
  P[0] = 1.0; P[1] = u; dP[0] = 0.0; dP[1] = 1.0;
  for (int n = 1; n < max_degree; ++n) {
    P[n + 1] = ((2 * n + 1) * u * P[n] - n * P[n - 1]) / (n + 1);
    dP[n + 1] = dP[n - 1] + (2 * n + 1) * P[n];
  }
  const double k = kEgm96_Re / r;
  double kn = k;   // (R/r)^n
  for (int n = 2; n <= max_degree; ++n) {
    kn *= k;
    a += mu * kJ[n] * kn / r2 * ((n + 1) * P[n] * r_hat - dP[n] * z_perp);
  }
  return a;
}

Vec3 ThirdBodyAcceleration(const Vec3& p, const Vec3& s, double mu_b) {
  const Vec3 d = s - p;
  const double dn = d.norm(), sn = s.norm();
  return mu_b * (d / (dn * dn * dn) - s / (sn * sn * sn));
}

}  // namespace satsim::astro
