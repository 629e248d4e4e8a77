// libFuzzer target: the scenario loader. Any input must end in a loaded scenario or a ScenarioError
// (or another std::exception with a message), never in a crash, a hang or a sanitizer report.
#include "fuzz_util.h"
#include "satsim/runtime/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 1 << 16) return 0;
  const std::string path = satsim::fuzz::AsFile(data, size, ".yaml");
  try {
    const satsim::runtime::Scenario s = satsim::runtime::LoadScenario(path);
    (void)s.Processes();
  } catch (const std::exception&) {
  }
  return 0;
}
