// Paced mode's timing against the wall clock (docs/runtime.md, hardware in the loop): how late each step was.
#pragma once

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

namespace satsim::runtime {

// A step's lateness: the wall time at which its StepBegin (the plant's outputs of the step with it) was on
// the bus, less the wall time the step was due (start + t / pace). Never negative in practice: the clock
// sleeps until the due time, then integrates and publishes. Kept as a histogram of 1 µs bins up to 50 ms
// (400 kB, whatever the run's length: a day of 100 Hz steps is 8.6 million), each later step exactly.
class PacingRecord {
 public:
  void Add(double lateness_s);
  uint64_t steps() const { return steps_; }
  // {steps, lateness_p50_ms, lateness_p99_ms, lateness_max_ms, late_over_1ms}: percentiles by nearest rank
  // (the smallest value with at least p % of the steps at or below it), to the microsecond below 50 ms.
  nlohmann::json Summary() const;

 private:
  static constexpr int kBins = 50000;   // [0, 50 ms) in 1 µs bins
  std::vector<uint64_t> bins_ = std::vector<uint64_t>(kBins, 0);
  std::vector<double> late_s_;          // the steps at or above 50 ms, exactly
  uint64_t steps_ = 0, over_1ms_ = 0;
  double max_s_ = 0;
};

}  // namespace satsim::runtime
