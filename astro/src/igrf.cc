#include "satsim/astro/igrf.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "satsim/astro/constants.h"

#ifndef SATSIM_ASTRO_DATA_DIR
#define SATSIM_ASTRO_DATA_DIR "astro/data"
#endif

namespace satsim::astro {

namespace {
constexpr int kMaxDegree = 13;
}

Igrf13 Igrf13::Load(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot read the IGRF coefficient file " + path);
  Igrf13 m;
  const int size = Index(kMaxDegree, kMaxDegree) + 1;
  m.g_.assign(size, 0.0);
  m.h_.assign(size, 0.0);
  m.g_sv_.assign(size, 0.0);
  m.h_sv_.assign(size, 0.0);
  std::string line;
  int line_no = 0, read = 0;
  while (std::getline(f, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    char kind = 0;
    int n = -1, mm = -1;
    double value = 0, sv = 0;
    if (!(s >> kind >> n >> mm >> value >> sv) || (kind != 'g' && kind != 'h') || n < 1 || n > kMaxDegree ||
        mm < 0 || mm > n || (kind == 'h' && mm == 0)) {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": expected 'g|h n m value sv' with 1 <= n <= 13, 0 <= m <= n");
    }
    (kind == 'g' ? m.g_ : m.h_)[Index(n, mm)] = value;
    (kind == 'g' ? m.g_sv_ : m.h_sv_)[Index(n, mm)] = sv;
    ++read;
  }
  if (read != 195) throw std::runtime_error(path + ": " + std::to_string(read) + " coefficients, 195 expected");
  return m;
}

const Igrf13& Igrf13::Default() {
  static const Igrf13 model = [] {
    const char* dir = std::getenv("SATSIM_DATA_DIR");
    return Load(std::string(dir && *dir ? dir : SATSIM_ASTRO_DATA_DIR) + "/igrf13_2020.txt");
  }();
  return model;
}

double Igrf13::g(int n, int m, double year) const { return g_[Index(n, m)] + (year - epoch_year_) * g_sv_[Index(n, m)]; }
double Igrf13::h(int n, int m, double year) const { return h_[Index(n, m)] + (year - epoch_year_) * h_sv_[Index(n, m)]; }

Vec3 Igrf13::FieldE(const Vec3& p, double year, int max_degree) const {
  const int N = std::min(max_degree, kMaxDegree);
  const double r = p.norm();
  const double theta = std::acos(std::clamp(p.z() / r, -1.0, 1.0));
  const double phi = std::atan2(p.y(), p.x());
  const double ct = std::cos(theta);
  const double st = std::max(std::sin(theta), 1e-12);
  // Schmidt semi-normalized P_n^m and dP_n^m/dtheta.
  double P[kMaxDegree + 1][kMaxDegree + 1] = {}, dP[kMaxDegree + 1][kMaxDegree + 1] = {};
  P[0][0] = 1.0;
  for (int n = 1; n <= N; ++n) {
    if (n == 1) {
      P[1][1] = st;
      dP[1][1] = ct;
    } else {
      const double k = std::sqrt((2.0 * n - 1.0) / (2.0 * n));
      P[n][n] = k * st * P[n - 1][n - 1];
      dP[n][n] = k * (ct * P[n - 1][n - 1] + st * dP[n - 1][n - 1]);
    }
    for (int m = 0; m < n; ++m) {
      const double a = std::sqrt(static_cast<double>(n * n - m * m));
      const double b = n >= 2 ? std::sqrt(static_cast<double>((n - 1) * (n - 1) - m * m)) : 0.0;
      const double p2 = n >= 2 ? P[n - 2][m] : 0.0, dp2 = n >= 2 ? dP[n - 2][m] : 0.0;
      P[n][m] = ((2 * n - 1) * ct * P[n - 1][m] - b * p2) / a;
      dP[n][m] = ((2 * n - 1) * (ct * dP[n - 1][m] - st * P[n - 1][m]) - b * dp2) / a;
    }
  }
  const double ar = constants::kIgrf13_RefRadius / r;
  double br = 0, bt = 0, bp = 0, arn = ar * ar;   // (a/r)^(n+2) starts at n = 0
  for (int n = 1; n <= N; ++n) {
    arn *= ar;
    for (int m = 0; m <= n; ++m) {
      const double gm = g(n, m, year), hm = m > 0 ? h(n, m, year) : 0.0;
      const double c = std::cos(m * phi), s = std::sin(m * phi);
      br += (n + 1) * arn * (gm * c + hm * s) * P[n][m];
      bt -= arn * (gm * c + hm * s) * dP[n][m];
      bp -= arn * m * (-gm * s + hm * c) * P[n][m] / st;
    }
  }
  const double cp = std::cos(phi), sp = std::sin(phi);
  const Vec3 r_hat(st * cp, st * sp, ct), t_hat(ct * cp, ct * sp, -st), p_hat(-sp, cp, 0);
  return 1e-9 * (br * r_hat + bt * t_hat + bp * p_hat);
}

double DecimalYear(double days) { return 2000.0 + (days + 0.5) / 365.25; }

}  // namespace satsim::astro
