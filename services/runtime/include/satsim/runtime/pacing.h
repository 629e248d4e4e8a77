// Paced mode's timing against the wall clock (docs/runtime.md, hardware in the loop): how late each step was.
#pragma once

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

namespace satsim::runtime {

// A step's lateness: the wall time at which its StepBegin (the plant's outputs of the step with it) was on
// the bus, less the wall time the step was due (start + t / pace). Never negative in practice: the clock
// sleeps until the due time, then integrates and publishes.
class PacingRecord {
 public:
  void Add(double lateness_s) { lateness_s_.push_back(lateness_s); }
  size_t steps() const { return lateness_s_.size(); }
  // {steps, lateness_p50_ms, lateness_p99_ms, lateness_max_ms, late_over_1ms}: percentiles by nearest rank
  // (the smallest value with at least p % of the steps at or below it).
  nlohmann::json Summary() const;

 private:
  std::vector<double> lateness_s_;
};

}  // namespace satsim::runtime
