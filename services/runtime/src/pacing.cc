#include "satsim/runtime/pacing.h"

#include <algorithm>
#include <cmath>

namespace satsim::runtime {

nlohmann::json PacingRecord::Summary() const {
  nlohmann::json j;
  j["steps"] = lateness_s_.size();
  if (lateness_s_.empty()) return j;
  std::vector<double> sorted = lateness_s_;
  std::sort(sorted.begin(), sorted.end());
  const auto rank = [&](double p) {   // nearest rank: ceil(p N), 1-based
    const size_t r = static_cast<size_t>(std::ceil(p * static_cast<double>(sorted.size())));
    return sorted[std::clamp<size_t>(r, 1, sorted.size()) - 1];
  };
  j["lateness_p50_ms"] = rank(0.50) * 1e3;
  j["lateness_p99_ms"] = rank(0.99) * 1e3;
  j["lateness_max_ms"] = sorted.back() * 1e3;
  j["late_over_1ms"] = static_cast<uint64_t>(sorted.end() - std::upper_bound(sorted.begin(), sorted.end(), 1e-3));
  return j;
}

}  // namespace satsim::runtime
