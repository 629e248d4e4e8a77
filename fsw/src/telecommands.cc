#include "satsim/fsw/telecommands.h"

#include <cmath>
#include <cstring>

namespace satsim::fsw {

namespace {
bool IsInteger(double v) { return std::isfinite(v) && v == std::floor(v); }
std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
}  // namespace


std::string TelecommandQueue::Check(const TcFrame& f, int64_t now_ns) const {
  const uint32_t crc = TelecommandCrc32(f);
  if (crc != f.crc32) return "crc32 = " + std::to_string(f.crc32) + " does not match the frame (" + std::to_string(crc) + ")";
  if (any_ && f.sequence_number <= last_sequence_) {
    return "sequence_number = " + std::to_string(f.sequence_number) + " must exceed the last accepted " +
           std::to_string(last_sequence_);
  }
  // (64-bit arithmetic: nothing wraps.)
  if (static_cast<uint64_t>(f.sequence_number) > static_cast<uint64_t>(last_sequence_) + limits_.sequence_window) {
    return "sequence_number = " + std::to_string(f.sequence_number) + " runs ahead of the last accepted " +
           std::to_string(last_sequence_) + " by more than the window of " + std::to_string(limits_.sequence_window);
  }
  if (std::string(TcName(f.command)) == "UNKNOWN") return "command = " + std::to_string(f.command) + " is not a known telecommand (0..6)";
  auto count = [&](size_t n) -> std::string {
    if (f.args.size() != n) {
      return std::string("args of ") + TcName(f.command) + ": " + std::to_string(f.args.size()) + " given, " +
             std::to_string(n) + " expected";
    }
    for (size_t i = 0; i < n; ++i) {
      if (!std::isfinite(f.args[i])) return "args[" + std::to_string(i) + "] is not finite";
    }
    return "";
  };
  std::string e;
  switch (static_cast<TcCommand>(f.command)) {
    case TcCommand::kNoop:
    case TcCommand::kThrusterOff: e = count(0); break;
    case TcCommand::kSetMode:
      if ((e = count(1)).empty() && !(IsInteger(f.args[0]) && f.args[0] >= 0 && f.args[0] <= limits_.max_mode)) {
        e = "args[0] (mode) = " + Num(f.args[0]) + " is not an integer in [0, " + std::to_string(limits_.max_mode) + "]";
      }
      break;
    case TcCommand::kSetAttitude:
      if ((e = count(5)).empty()) {
        const double n = std::sqrt(f.args[0] * f.args[0] + f.args[1] * f.args[1] + f.args[2] * f.args[2] + f.args[3] * f.args[3]);
        if (std::abs(n - 1) > 1e-6) e = "args[0..3] (q_NB) has norm " + Num(n) + ", not 1 within 1e-6";
        else if (f.args[4] < 0 || f.args[4] > 3600) e = "args[4] (slew time) = " + Num(f.args[4]) + " s is out of [0, 3600]";
      }
      break;
    case TcCommand::kBurnAttitude:
      if ((e = count(1)).empty() && !(IsInteger(f.args[0]) && f.args[0] >= 1 && f.args[0] <= 4)) {
        e = "args[0] (axis) = " + Num(f.args[0]) + " is not 1 (+Y), 2 (-Y), 3 (+Z) or 4 (-Z)";
      }
      break;
    case TcCommand::kThrusterOn:
      if ((e = count(2)).empty()) {
        if (!(f.args[0] > 0 && f.args[0] <= limits_.max_burn_s)) {
          e = "args[0] (duration) = " + Num(f.args[0]) + " s is out of (0, " + Num(limits_.max_burn_s) + "]";
        } else if (f.args[1] != 1 && f.args[1] != -1) {
          e = "args[1] (sign) = " + Num(f.args[1]) + " is not +1 or -1";
        }
      }
      break;
    case TcCommand::kDeviceFailure:
      if ((e = count(2)).empty()) {
        if (!(IsInteger(f.args[0]) && f.args[0] >= 0 && f.args[0] <= 15)) e = "args[0] (device) = " + Num(f.args[0]) + " is not an integer in [0, 15]";
        else if (!(IsInteger(f.args[1]) && f.args[1] >= 0 && f.args[1] <= 5)) e = "args[1] (health) = " + Num(f.args[1]) + " is not an integer in [0, 5]";
      }
      break;
  }
  if (!e.empty()) return e;
  if (f.exec_time_ns <= now_ns + limits_.min_lead_ns) {
    return "exec_time_ns = " + std::to_string(f.exec_time_ns) + " is not after now + lead (" +
           std::to_string(now_ns + limits_.min_lead_ns) + ")";
  }
  if (f.exec_time_ns - now_ns > limits_.max_lead_ns) {
    return "exec_time_ns = " + std::to_string(f.exec_time_ns) + " is more than " + std::to_string(limits_.max_lead_ns) +
           " ns ahead";
  }
  if (queue_.size() >= limits_.max_queue) return "queue full (" + std::to_string(limits_.max_queue) + " pending)";
  return "";
}

TcVerdict TelecommandQueue::Submit(const TcFrame& f, int64_t now_ns) {
  const std::string reason = Check(f, now_ns);
  if (!reason.empty()) {
    ++rejected_;
    return {false, reason};
  }
  queue_.emplace(std::make_pair(f.exec_time_ns, f.sequence_number), f);
  last_sequence_ = f.sequence_number;
  any_ = true;
  ++accepted_;
  return {true, ""};
}

std::vector<TcFrame> TelecommandQueue::TakeDue(int64_t now_ns) {
  std::vector<TcFrame> out;
  while (!queue_.empty() && queue_.begin()->first.first <= now_ns) {
    out.push_back(queue_.begin()->second);
    queue_.erase(queue_.begin());
  }
  return out;
}

}  // namespace satsim::fsw
