// The International Geomagnetic Reference Field, 13th generation, to degree 13 with its secular
// variation (valid 2020-2025; extrapolated linearly outside, as the official programs do).
// Coefficients: plant/data/igrf13_2020.txt (extracted from the official igrf13coeffs.txt).
//
// In geocentric spherical coordinates (r, colatitude theta, east longitude phi), a = 6371.2 km:
//   B_r     =  sum_n (n+1) (a/r)^(n+2) sum_m (g cos m phi + h sin m phi) P_n^m(cos theta)
//   B_theta = -sum_n (a/r)^(n+2) sum_m (g cos m phi + h sin m phi) dP_n^m/dtheta
//   B_phi   = -1/sin(theta) sum_n (a/r)^(n+2) sum_m m (-g sin m phi + h cos m phi) P_n^m
// with Schmidt semi-normalized associated Legendre functions by the usual recursions.
#pragma once

#include <string>
#include <vector>

#include "satsim/astro/frames.h"

namespace satsim::astro {

class Igrf13 {
 public:
  // Reads the coefficient file; throws std::runtime_error naming the file and line on bad input.
  static Igrf13 Load(const std::string& path);
  // The file shipped with the project ($SATSIM_DATA_DIR, else the source tree's plant/data).
  static const Igrf13& Default();

  // [T] field at p_E [m] (Earth-fixed, geocentric), expressed in E, at `decimal_year` (e.g. 2026.2),
  // using degrees 1..max_degree (13 = all).
  Vec3 FieldE(const Vec3& p_E, double decimal_year, int max_degree = 13) const;
  // Coefficients at a date [nT] (g_n^m, h_n^m).
  double g(int n, int m, double decimal_year) const;
  double h(int n, int m, double decimal_year) const;

 private:
  static int Index(int n, int m) { return n * (n + 1) / 2 + m; }
  std::vector<double> g_, h_, g_sv_, h_sv_;   // by Index(n, m), n = 0..13
  double epoch_year_ = 2020.0;
};

// Decimal year of a date given as days since J2000.0 (UTC): 2000.0 + days/365.25 + 0.5/365.25.
double DecimalYear(double days_since_j2000);

}  // namespace satsim::astro
