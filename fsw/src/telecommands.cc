#include "satsim/fsw/telecommands.h"

#include <cmath>
#include <cstring>

namespace satsim::fsw {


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
  std::string e = link::CheckArguments(f);
  if (e.empty() && f.command == static_cast<int32_t>(TcCommand::kSetMode) && f.args[0] > limits_.max_mode) {
    e = link::OutOfRange(f, 0, 0, limits_.max_mode);
  }
  if (e.empty() && f.command == static_cast<int32_t>(TcCommand::kThrusterOn) && f.args[0] > limits_.max_burn_s) {
    e = link::OutOfRange(f, 0, 0, limits_.max_burn_s);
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
