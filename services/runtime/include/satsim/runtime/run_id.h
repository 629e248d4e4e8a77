// A run's identity (docs/reliability.md): every process of a run carries its id, and the DDS adapter
// puts the run's endpoints in a partition of their own.
#pragma once

#include <string>

namespace satsim::runtime {

// A run id is 1..64 characters of [0-9a-zA-Z_-]; throws std::invalid_argument naming `what` otherwise.
void CheckRunId(const std::string& run_id, const std::string& what);
// A fresh random run id (16 hex digits from the kernel's random source).
std::string NewRunId();
// The partition of a run's endpoints.
std::string RunPartition(const std::string& run_id);

}  // namespace satsim::runtime
