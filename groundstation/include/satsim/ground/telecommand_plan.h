// A plan's burns as time-tagged telecommands (link/telecommand_frame.h): for each burn BURN_ATTITUDE `settle`
// seconds before it, THRUSTER_ON [duration, sign] at its start, THRUSTER_OFF at its end; sequence numbers
// from `first_sequence`, each frame with its CRC-32. No DDS.
#pragma once

#include <cstdint>
#include <vector>

#include "satsim/link/telecommand_frame.h"
#include "satsim/ground/planner.h"

namespace satsim::ground {

std::vector<link::TcFrame> BurnsToTelecommands(const std::vector<PlannedBurn>& burns, uint32_t first_sequence,
                                              double settle = 600);
// 1 = +Y, 2 = -Y, 3 = +Z, 4 = -Z (the TC's axis code) from the attitude's name; 0 if unknown.
int AxisCode(const std::string& attitude);

}  // namespace satsim::ground
