#include "satsim/runtime/pacing.h"

#include <algorithm>
#include <cmath>

namespace satsim::runtime {

void PacingRecord::Add(double lateness_s) {
  const double s = std::max(lateness_s, 0.0);
  const double us = std::floor(s * 1e6);
  if (us < kBins) ++bins_[static_cast<size_t>(us)];
  else late_s_.push_back(s);
  ++steps_;
  over_1ms_ += s > 1e-3 ? 1 : 0;
  max_s_ = std::max(max_s_, s);
}

nlohmann::json PacingRecord::Summary() const {
  nlohmann::json j;
  j["steps"] = steps_;
  if (steps_ == 0) return j;
  std::vector<double> late = late_s_;
  std::sort(late.begin(), late.end());
  // The value of rank r (1-based): the upper edge of its bin below 50 ms (never below the value), else exact.
  const auto at_rank = [&](uint64_t r) {
    uint64_t seen = 0;
    for (int b = 0; b < kBins; ++b) {
      seen += bins_[b];
      if (seen >= r) return std::min((b + 1) * 1e-6, max_s_);
    }
    return late[r - seen - 1];
  };
  const auto rank = [&](double p) {   // nearest rank: ceil(p N)
    const auto r = static_cast<uint64_t>(std::ceil(p * static_cast<double>(steps_)));
    return at_rank(std::clamp<uint64_t>(r, 1, steps_));
  };
  j["lateness_p50_ms"] = rank(0.50) * 1e3;
  j["lateness_p99_ms"] = rank(0.99) * 1e3;
  j["lateness_max_ms"] = max_s_ * 1e3;
  j["late_over_1ms"] = over_1ms_;
  return j;
}

}  // namespace satsim::runtime
