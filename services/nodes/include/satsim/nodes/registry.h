// Node kinds: which factory builds a node from its scenario entry, and which executable hosts it.
#pragma once

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "satsim/astro/kepler.h"
#include "satsim/runtime/config.h"
#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {

// A node as its kind declares it: its ports (with the scenario's wiring applied) and whether it runs at
// every step, learnt without building the node (docs/runtime.md, "Declared ports"). Throws ScenarioError
// for an unknown kind or a bad wiring; the node's other fields are checked when it is built.
runtime::NodeDeclaration DeclareNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
std::vector<runtime::NodeDeclaration> DeclareAllNodes(const runtime::Scenario& scenario);
// Builds a node (validating its configuration: errors name file, line, field and range), wired.
std::unique_ptr<runtime::Node> MakeNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
// Builds every node of the scenario, in execution order.
std::vector<std::unique_ptr<runtime::Node>> MakeAllNodes(const runtime::Scenario& scenario);
// Builds the named nodes only, in execution order (a process's own nodes; the others it declares).
std::vector<std::unique_ptr<runtime::Node>> MakeNodes(const runtime::Scenario& scenario,
                                                      const std::set<std::string>& names);
// The executable that hosts nodes of this kind: satsim-plant, satsim-devices, satsim-fsw, satsim-ground.
std::string ExecutableForKind(const std::string& kind);
std::vector<std::string> KnownKinds();
// Validates the scenario's structure from the kinds' declarations, building no node: kinds, wiring, one
// type per topic, process grouping. Returns every node's declaration. Throws ScenarioError.
std::vector<runtime::NodeDeclaration> ValidateWiring(const runtime::Scenario& scenario);
// ValidateWiring, then every node's own fields (each node is built once, and dropped). Throws ScenarioError.
void ValidateScenario(const runtime::Scenario& scenario);

// A reader of a node's own fields (the common fields name, kind, process, lookahead, on_loss are known).
runtime::ConfigReader NodeConfig(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);

// The initial orbit of a plant's `orbit:` mapping (docs/scenario.md): altitude_km or semi_major_axis_km,
// eccentricity, inclination_deg, raan_deg, arg_perigee_deg, true_anomaly_deg. (The plant node and the
// ground station's commands read it the same way.)
astro::OrbitalElements ReadOrbitElements(const runtime::ConfigReader& orbit);

// The UDP ends of a ccsds_link node (docs/ground-link.md) as its fields give them, with the node's defaults:
// what the node binds and sends to, and what a ground program (satsim-ground, the ground station on the link)
// must use. Reads only these fields (the node's reader checks the rest).
struct CcsdsLinkEnds {
  std::string node;   // the ccsds_link node's name
  uint16_t spacecraft_id = 1;
  uint16_t apid = 100;
  int tc_port = 10025, tm_port = 10015, leap_seconds = 37;
};
CcsdsLinkEnds CcsdsLinkEndsOf(const runtime::ConfigReader& link_fields, const runtime::NodeSpec& spec);
// The ccsds_link node of spacecraft `spacecraft_id` (0: the scenario's only one). Throws ScenarioError-like
// std::runtime_error naming the file when there is none, or more than one for it.
CcsdsLinkEnds FindCcsdsLink(const runtime::Scenario& scenario, uint16_t spacecraft_id = 0);

}  // namespace satsim::nodes

#include "satsim/ground/planner.h"
#include "satsim/ground/site.h"

namespace satsim::nodes {

// Paper 002's maintenance as a scenario states it (docs/ground.md): the `maintenance:` mapping of the
// scenario's ground_station node (bounds, margins, Sun limits, windows, cycle), the thrust and specific
// impulse of its thruster node, the mass of its plant. A scenario without a ground station gets the
// library's defaults (and the thruster's and plant's values when present).
struct MaintenanceSetup {
  ground::MaintenanceConfig config;
  std::string planner = "paper";   // paper | naive | none
  double cycle = 14 * 86400;       // [s] planning cycle
  double settle = 600;             // [s] BURN_ATTITUDE this long before each burn
  double mass = 1000;              // [kg] at the start (the plant's mass_kg)
  double propellant = 0;           // [kg] at the start (the thruster's propellant_kg)
  astro::OrbitalElements initial{};   // the plant's initial orbit
};
// A ground station's `site:` mapping (docs/scenario.md): latitude_deg, longitude_deg, height_m (0),
// elevation_mask_deg (5). (The ground station and the contact evaluator read it the same way.)
ground::GroundSite ReadGroundSite(const runtime::ConfigReader& site);

// In a fleet, `spacecraft` names the spacecraft whose plant and thruster count (the ground station is the
// shared one); a single spacecraft's scenario ignores it.
MaintenanceSetup ReadMaintenanceSetup(const runtime::Scenario& scenario, const std::string& spacecraft = "");

}  // namespace satsim::nodes
