// The plant node: wraps plant::SpacecraftPlant. Owns sim time (it is the clock's node).
// At step k it integrates [t_k-1, t_k] with the actuation received for step k-1, then publishes the
// state at t_k. It writes DIR/truth.csv (every published state, %.17g: exact round trip). Each actuation
// input is optional: the latest sample holds until the next; a malformed one fails the run, naming its source.
//
// Ports of kind `plant` (port, direction, default topic, type; the topic's rate, docs/icd.md):
//   attitude     in   satsim/act/attitude       AttitudeCommand        on change (every `aim_step_s` during burns)
//   cmg          in   satsim/act/cmg            CmgActuation           device `rate_hz`
//   environment  out  satsim/plant/environment  Environment            every step
//   events       out  satsim/plant/event        OrbitEvent             on event (root-found inside the last step)
//   mtb          in   satsim/act/mtb            MagnetorquerActuation  device `rate_hz` (mean dipole of the interval)
//   sad          in   satsim/act/sad            SolarArrayActuation    device `rate_hz`
//   thruster     in   satsim/act/thruster       ThrusterActuation      as the status
//   truth        out  satsim/plant/truth        PlantTruth             every step
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {
std::unique_ptr<runtime::Node> MakePlantNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
// The kind's port table (the `attitude` input only with ideal_attitude: the orbit FSW aims the body).
runtime::PortTable PlantPorts(bool ideal_attitude);
}
