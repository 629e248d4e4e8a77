// libFuzzer target: the plan reader of satsim-ground uplink (ground/plan_file.h). Any text ends in a plan
// whose every field is in range or in a PlanError.
#include <cstdlib>
#include <string>

#include "satsim/ground/plan_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto plan = satsim::ground::ReadPlan(text, "fuzz.json");
    for (const auto& tc : plan.telecommands) {
      if (tc.sequence_number == 0 || tc.command < 0 || tc.command > 6 || tc.exec_time_ns < 0 ||
          tc.args.size() > satsim::ground::kMaxTelecommandArgs) {
        std::abort();
      }
    }
  } catch (const satsim::ground::PlanError&) {
  }
  return 0;
}
