#include "satsim/ground/telecommand_plan.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "satsim/link/telecommand_dictionary.h"

namespace satsim::ground {

int AxisCode(const std::string& a) { return link::BurnAxisCode(a); }

std::vector<link::TcFrame> BurnsToTelecommands(const std::vector<PlannedBurn>& burns, uint32_t first_sequence,
                                              double settle) {
  std::vector<PlannedBurn> sorted = burns;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.t_start < b.t_start; });
  std::vector<link::TcFrame> out;
  uint32_t seq = first_sequence;
  auto add = [&](link::TcCommand c, double t, std::vector<double> args) {
    link::TcFrame f{seq++, static_cast<int32_t>(c), static_cast<int64_t>(std::llround(t * 1e9)), std::move(args), 0};
    f.crc32 = link::TelecommandCrc32(f);
    out.push_back(f);
  };
  for (const auto& b : sorted) {
    const int axis = AxisCode(b.attitude);
    if (axis == 0) throw std::invalid_argument("burn at " + std::to_string(b.t_start) + " s has no attitude");
    add(link::TcCommand::kBurnAttitude, b.t_start - settle, {static_cast<double>(axis)});
    add(link::TcCommand::kThrusterOn, b.t_start, {b.duration, b.dv >= 0 ? 1.0 : -1.0});
    add(link::TcCommand::kThrusterOff, b.t_start + b.duration, {});
  }
  return out;
}

}  // namespace satsim::ground
