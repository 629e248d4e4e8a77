// The ground link's OpenC3 COSMOS plugin (a target SATSIM with its command and telemetry definitions, and
// the UDP interface to the link), generated from link/pus.h's tables like the XTCE mission database
// (xtce.h): no hand-kept copy. `satsim-ground mdb --cosmos DIR` writes it (groundstation/cosmos/ is its
// output, checked by link_test's Cosmos.* to equal the generator's); docs/ground-link.md says how to load it.
#pragma once

#include <string>
#include <vector>

namespace satsim::link {

struct CosmosFile {
  std::string path;   // relative to the plugin's directory: "plugin.txt", "targets/SATSIM/cmd_tlm/cmd.txt"
  std::string text;
};

// plugin.txt (the UDP interface on 127.0.0.1, the CRC-16 protocol), targets/SATSIM/target.txt, and
// targets/SATSIM/cmd_tlm/cmd.txt, tlm.txt: one COMMAND per TC, one TELEMETRY per TM (one per housekeeping
// structure for TM(3,25)), every field at its bit offset, big-endian.
std::vector<CosmosFile> CosmosPlugin();

}  // namespace satsim::link
