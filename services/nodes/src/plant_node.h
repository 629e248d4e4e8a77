// The plant node: wraps plant::SpacecraftPlant. Owns sim time (it is the clock's node).
//   inputs : satsim/act/mtb (MagnetorquerActuation, optional: held until the next sample)
//   outputs: satsim/plant/truth (PlantTruth), satsim/plant/environment (Environment)
// At step k it integrates [t_k-1, t_k] with the actuation received for step k-1, then publishes the
// state at t_k. It writes DIR/truth.csv (every published state, %.17g: exact round trip).
#pragma once

#include <memory>

#include "satsim/runtime/node.h"
#include "satsim/runtime/scenario.h"

namespace satsim::nodes {
std::unique_ptr<runtime::Node> MakePlantNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario);
}
