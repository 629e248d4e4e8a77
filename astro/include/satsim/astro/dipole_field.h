// Tilted-dipole geomagnetic field (paper 000): the degree-1 part of IGRF-13 (epoch 2020), fixed in
// the Earth-fixed frame E.
//   B(r) = (a/|r|)^3 B0 [3 (m.r^) r^ - m],  m = (g11, h11, g10)/B0 in E,  B0 = |(g10, g11, h11)|
// which is the paper's B = V b with b along m_E - 3<m_E, r^> r^ for the axis m_E = -m.
#pragma once

#include "satsim/astro/frames.h"

namespace satsim::astro {

class TiltedDipoleField {
 public:
  TiltedDipoleField();
  // Field [T] at position p_E [m] (Earth-fixed), expressed in E.
  Vec3 FieldE(const Vec3& p_E) const;
  // Field [T] at inertial position p_N for Earth rotation angle gmst, expressed in N.
  Vec3 FieldN(const Vec3& p_N, double gmst) const;
  const Vec3& dipole_unit_E() const { return m_E_; }
  double b0() const { return b0_; }

 private:
  Vec3 m_E_;
  double b0_;
};

}  // namespace satsim::astro
