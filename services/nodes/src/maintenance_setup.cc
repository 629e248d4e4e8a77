// The maintenance configuration of a scenario (registry.h): read once, by the ground station, the
// maintenance evaluator and `satsim-ground maintain/plan`, so that they all plan the same way.
#include "satsim/nodes/registry.h"

#include "satsim/astro/constants.h"

namespace satsim::nodes {

using namespace satsim::runtime;

ground::GroundSite ReadGroundSite(const ConfigReader& s) {
  ground::GroundSite site;
  site.latitude_deg = s.Number("latitude_deg", -90.0, 90.0);
  site.longitude_deg = s.Number("longitude_deg", -180.0, 360.0);
  site.height_m = s.Number("height_m", -500.0, 9000.0, 0.0);
  site.elevation_mask_deg = s.Number("elevation_mask_deg", 0.0, 89.0, 5.0);
  return site;
}

MaintenanceSetup ReadMaintenanceSetup(const Scenario& sc, const std::string& spacecraft) {
  using constants::kDeg;
  MaintenanceSetup m;
  ground::MaintenanceConfig& c = m.config;
  // The nodes as the scenario file lists them: a replayed scenario (`satsim plot`) has the plant, the
  // thruster and the ground station replaced by a replay node, yet their configuration still holds.
  // A fleet's spacecraft: its own plant and thruster, and the shared ground station.
  std::vector<NodeSpec> specs;
  auto of_spacecraft = [&](const std::vector<NodeSpec>& nodes) {
    specs.clear();
    bool plant = false;
    for (const NodeSpec& spec : nodes) {
      if (spec.spacecraft == spacecraft || spec.spacecraft.empty()) specs.push_back(spec);
      plant |= spec.kind == "plant" && spec.spacecraft == spacecraft;
    }
    return plant;
  };
  if (!sc.fleet()) {
    specs = sc.nodes;
  } else if (!of_spacecraft(sc.nodes) && !sc.file.empty()) {
    // A replayed fleet (`satsim plot`): the spacecraft's plant is a replay here; its entry is in the file.
    const Scenario listed_fleet = LoadScenario(sc.file);
    of_spacecraft(listed_fleet.nodes);
  }
  const YAML::Node listed = sc.root ? sc.root["nodes"] : YAML::Node();
  if (!sc.fleet() && listed && listed.IsSequence() && listed.size() >= specs.size()) {
    specs.clear();
    for (const YAML::Node& n : listed) {
      NodeSpec spec;
      spec.name = n["name"] ? n["name"].as<std::string>() : "";
      spec.kind = n["kind"] ? n["kind"].as<std::string>() : "";
      spec.path = "nodes." + spec.name;
      spec.config = n;
      specs.push_back(spec);
    }
  }
  for (const NodeSpec& spec : specs) {
    if (spec.kind == "plant") {
      // Only the fields needed here; the plant node validates the rest.
      ConfigReader r = NodeConfig(spec, sc);
      m.mass = r.Number("mass_kg", 1e-3, 1e7, 1000.0);
      m.initial = ReadOrbitElements(r.Child("orbit"));
      const ConfigReader models = r.OptionalChild("models");
      c.forces.zonal_degree = static_cast<int>(models.Integer("zonal_degree", 0, 6, 2));
      c.forces.sun = models.Bool("sun", false);
      c.forces.moon = models.Bool("moon", false);
    } else if (spec.kind == "thruster") {
      ConfigReader r = NodeConfig(spec, sc);
      c.thrust = r.Number("thrust_N", 0.0, 1e5);
      c.isp = r.Number("isp_s", 1.0, 1e5);
      m.propellant = r.Number("propellant_kg", 0.0, 1e6);
    }
  }
  for (const NodeSpec& spec : specs) {
    if (spec.kind != "ground_station") continue;
    ConfigReader r = NodeConfig(spec, sc);
    m.planner = r.Choice("planner", {"paper", "naive", "none"}, "paper");
    m.cycle = r.Number("cycle_days", 0.5, 365.0, 14.0) * 86400;
    ConfigReader x = r.OptionalChild("maintenance");
    c.hp_min_km = x.Number("hp_min_km", 100.0, 100000.0, c.hp_min_km);
    c.hp_max_km = x.Number("hp_max_km", 100.0, 100000.0, c.hp_max_km);
    if (!(c.hp_max_km > c.hp_min_km)) x.Fail("hp_max_km", "must be above hp_min_km");
    c.hp_margin_km = x.Number("hp_margin_km", 0.0, 0.5 * (c.hp_max_km - c.hp_min_km), c.hp_margin_km);
    c.raan_dev_max_deg = x.Number("raan_dev_max_deg", 0.01, 90.0, c.raan_dev_max_deg);
    c.nominal_raan_rate = x.Number("nominal_raan_rate_degpd", -10.0, 10.0, 0.0) * kDeg / 86400;
    c.max_burn = x.Number("max_burn_h", 0.01, 24.0, c.max_burn / 3600) * 3600;
    c.compensate_period = x.Bool("compensate_period", c.compensate_period);
    c.lead_time = x.Number("lead_time_days", 0.0, 60.0, c.lead_time / 86400) * 86400;
    c.horizon = x.Number("horizon_days", 1.0, 730.0, c.horizon / 86400) * 86400;
    m.settle = x.Number("settle_s", 0.0, 86400.0, m.settle);
    c.limits.psi = x.Number("sun_xy_plane_max_deg", 0.0, 90.0, c.limits.psi / kDeg) * kDeg;
    c.limits.delta = x.Number("sun_y_margin_deg", 0.0, 90.0, c.limits.delta / kDeg) * kDeg;
    c.limit_margin = x.Number("planning_margin_deg", 0.0, 10.0, c.limit_margin / kDeg) * kDeg;
    c.windows.apogee_half_width = x.Number("apogee_window_deg", 0.0, 90.0, c.windows.apogee_half_width / kDeg) * kDeg;
    c.windows.perigee_half_width = x.Number("perigee_window_deg", 0.0, 90.0, c.windows.perigee_half_width / kDeg) * kDeg;
    x.Finish();
    break;
  }
  return m;
}

}  // namespace satsim::nodes
