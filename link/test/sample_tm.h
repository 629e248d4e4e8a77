// A TM packet with fixed, recognisable header values (APID 100, sequence 1234, counter 77, destination 7,
// time 2145916837.25 s TAI) for the decoder tests of the mission database and the COSMOS definitions.
#pragma once

#include <vector>

#include "satsim/link/pus.h"

namespace satsim::link::test {

inline TmPacket SampleTm(uint8_t service, uint8_t subtype, std::vector<uint8_t> data) {
  TmPacket p;
  p.apid = 100;
  p.sequence_count = 1234;
  p.service = service;
  p.subtype = subtype;
  p.message_type_counter = 77;
  p.destination_id = 7;
  p.time = CucFromSeconds(2145916837.25);
  p.source_data = std::move(data);
  return p;
}

}  // namespace satsim::link::test
