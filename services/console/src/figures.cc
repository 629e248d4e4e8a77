#include "satsim/console/figures.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "satsim/astro/constants.h"
#include "satsim/astro/kepler.h"
#include "satsim/fsw/cmg_steering.h"

namespace satsim::console {

namespace {
bool Vec(const Values& v, const std::string& name, int n, double* out) {
  for (int i = 0; i < n; ++i) {
    auto it = v.find(name + "[" + std::to_string(i) + "]");
    if (it == v.end()) return false;
    out[i] = it->second;
  }
  return true;
}
constexpr double kDeg = M_PI / 180.0;
}  // namespace

Values DeriveFigures(const Values* truth, const Values* env) {
  Values out;
  double p[3], v[3], q[4], s_N[3], gmst = 0;
  const bool have_q = truth && Vec(*truth, "q_NB", 4, q);
  const Eigen::Quaterniond q_NB = have_q ? Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized() : Eigen::Quaterniond::Identity();
  if (have_q && env && Vec(*env, "u_sun_N", 3, s_N) && truth->count("panel_angle")) {
    const double g = truth->at("panel_angle");
    const Eigen::Vector3d np_N = q_NB * Eigen::Vector3d(-std::sin(g), std::cos(g), 0);
    const Eigen::Vector3d s = Eigen::Vector3d(s_N[0], s_N[1], s_N[2]).normalized();
    out["phi_sp_deg"] = std::acos(std::clamp(np_N.dot(s), -1.0, 1.0)) / kDeg;
    const Eigen::Vector3d s_B = q_NB.conjugate() * s;
    for (int i = 0; i < 3; ++i) out["s_B[" + std::to_string(i) + "]"] = s_B[i];
    out["gamma_deg"] = g / kDeg;
  }
  double b[3];
  if (env && Vec(*env, "b_B", 3, b)) {
    for (int i = 0; i < 3; ++i) out["b_B[" + std::to_string(i) + "]"] = b[i];
  }
  if (env && env->count("gmst")) gmst = env->at("gmst");
  if (truth && Vec(*truth, "p_NB_N", 3, p) && Vec(*truth, "v_NB_N", 3, v)) {
    const Eigen::Vector3d p_N(p[0], p[1], p[2]);
    out["alt_km"] = (p_N.norm() - constants::kWgs84_Re) / 1e3;
    if (env && env->count("gmst")) {
      const Eigen::Vector3d p_E = Eigen::AngleAxisd(-gmst, Eigen::Vector3d::UnitZ()) * p_N;
      out["lat_deg"] = std::atan2(p_E.z(), std::hypot(p_E.x(), p_E.y())) / kDeg;
      out["lon_deg"] = std::atan2(p_E.y(), p_E.x()) / kDeg;
    }
    astro::CartesianState c;
    c.p_NB_N = p_N;
    c.v_NB_N = Eigen::Vector3d(v[0], v[1], v[2]);
    if (c.v_NB_N.squaredNorm() > 0 && c.p_NB_N.norm() > 0) {
      const astro::OrbitalElements el = astro::CartesianToElements(c, constants::kEgm96_Mu);
      if (el.eccentricity < 1) {
        out["h_pi_km"] = (el.semi_major_axis * (1 - el.eccentricity) - constants::kEgm96_Re) / 1e3;
        out["h_a_km"] = (el.semi_major_axis * (1 + el.eccentricity) - constants::kEgm96_Re) / 1e3;
      }
    }
  }
  double a[4];
  if (truth && Vec(*truth, "gimbal_angle", 4, a) && !truth->count("gimbal_angle[4]")) {
    const fsw::CmgGeometry g = fsw::CmgGeometry::FromAngles(fsw::Gimbals(a[0], a[1], a[2], a[3]));
    out["Psi"] = g.Psi();
    out["Delta"] = g.Delta();
  }
  return out;
}

std::vector<FigureDefault> DefaultFigures(const std::vector<std::string>& topics) {
  const auto has = [&](const char* k) { return std::find(topics.begin(), topics.end(), k) != topics.end(); };
  std::vector<FigureDefault> f;
  if (has("satsim/dev/mtb/cmd")) f.push_back({kFiguresTopic, "phi_sp_deg", "φ_s^p [deg]"});
  if (has("satsim/dev/cmg/cmd")) {
    f.push_back({kFiguresTopic, "Psi", "Ψ [-]"});
    f.push_back({kFiguresTopic, "Delta", "Δ [-]"});
  }
  if (has("satsim/dev/thruster/cmd")) f.push_back({kFiguresTopic, "h_pi_km", "h_π [km]"});
  if (f.empty()) f.push_back({kFiguresTopic, "alt_km", "altitude [km]"});
  return f;
}

}  // namespace satsim::console
