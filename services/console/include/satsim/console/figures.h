// What the console's page shows that is not a field of one topic, derived here with the project's own
// algorithms (so that the page only draws): the scenario's figures and the 3D view's and the map's inputs.
// From the newest truth and environment of one spacecraft, as flat columns (IdlSchema's names:
// "p_NB_N[0]", "gimbal_angle[3]"); a value whose inputs are missing is left out.
//   phi_sp_deg        angle between the panel normal n^p = q_NB (-sin g, cos g, 0) and the Sun (paper 000)
//   s_B[i], b_B[i]    the Sun direction and the field in body axes (the 3D view)
//   lat_deg, lon_deg  geocentric latitude and longitude of the sub-spacecraft point (GMST rotation)
//   alt_km            |p| - the Earth's equatorial radius
//   h_pi_km, h_a_km   osculating perigee and apogee heights (paper 002's h_pi: a (1 - e) - R_e)
//   Psi, Delta        of the four CMGs' true gimbal angles (paper 001, eq. 14 and the split)
#pragma once

#include <map>
#include <string>
#include <vector>

namespace satsim::console {

using Values = std::map<std::string, double>;

Values DeriveFigures(const Values* truth, const Values* environment);

// The figures a run's page plots by default, from the topics it has (magnetorquers: paper 000's phi_s^p;
// CMGs: paper 001's Psi and Delta; thrusters: paper 002's h_pi; else the altitude).
struct FigureDefault {
  std::string topic, column, label;
};
std::vector<FigureDefault> DefaultFigures(const std::vector<std::string>& topics);

inline constexpr const char* kFiguresTopic = "satsim/console/figures";

}  // namespace satsim::console
