#include "satsim/astro/dipole_field.h"

#include "satsim/astro/constants.h"

namespace satsim::astro {

TiltedDipoleField::TiltedDipoleField() {
  using namespace constants;
  const Vec3 g(kIgrf13_2020_g11, kIgrf13_2020_h11, kIgrf13_2020_g10);
  b0_ = g.norm();
  m_E_ = g / b0_;
}

Vec3 TiltedDipoleField::FieldE(const Vec3& p_E) const {
  const double r = p_E.norm();
  const Vec3 u = p_E / r;
  const double k = constants::kIgrf13_RefRadius / r;
  return (k * k * k) * b0_ * (3.0 * m_E_.dot(u) * u - m_E_);
}

Vec3 TiltedDipoleField::FieldN(const Vec3& p_N, double gmst) const {
  const Quat q_NE = EarthFixedAttitude(gmst);
  return q_NE * FieldE(q_NE.conjugate() * p_N);
}

}  // namespace satsim::astro
