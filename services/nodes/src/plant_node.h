// The plant node: wraps plant::SpacecraftPlant. Owns sim time (it is the clock's node).
//   inputs : satsim/act/mtb, satsim/act/cmg, satsim/act/sad, satsim/act/thruster (each optional: the
//            latest sample holds until the next; a malformed one fails the run, naming its source)
//   outputs: satsim/plant/truth (PlantTruth), satsim/plant/environment (Environment), one per step;
//            satsim/plant/event (OrbitEvent: ascending node, eclipse entry/exit, root-found)
// At step k it integrates [t_k-1, t_k] with the actuation received for step k-1, then publishes the
// state at t_k. It writes DIR/truth.csv (every published state, %.17g: exact round trip).
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {
std::unique_ptr<runtime::Node> MakePlantNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
}
