// spdlog set-up: every line names the process, the sim time and the step.
//   [2026-12-14 10:12:03.123] [satsim-plant] [t=12.000s step=12] [info] message
#pragma once

#include <spdlog/spdlog.h>

#include <cstdint>
#include <string>

namespace satsim::runtime {

// Installs the default logger: stderr plus, when log_file is not empty, that file (truncated).
void InitLogging(const std::string& process_name, const std::string& log_file = "",
                 spdlog::level::level_enum level = spdlog::level::info);
// The sim time and step that the next log lines carry (process-wide).
void SetLogSimTime(int64_t sim_time_ns, uint64_t step);

}  // namespace satsim::runtime
