// On-board telecommand handling (paper 002's uplink, issue 7): validation, a time-tagged queue and release
// at the tagged time. No DDS: the FSW node feeds it the received Telecommand samples and answers with
// TelecommandAck (idl/satsim.idl). A rejected command changes nothing on board.
//
// Validation, in this order (the first failure is the NACK's reason, naming the field and the limit):
//   crc32            CRC-32 (zlib's, IEEE 802.3) over sequence_number, command, exec_time_ns (little-endian
//                    u32, i32, i64) and the args (little-endian IEEE doubles) must match;
//   sequence_number  strictly greater than the last accepted one (0 before the first), and ahead of it by at
//                    most the window (Limits::sequence_window, default 1,024): no single telecommand, a
//                    4294967295 say, can leave every later number "not above the last accepted";
//   command          a known TelecommandId;
//   args             the count, kinds and ranges of the link's telecommand dictionary
//                    (link/telecommand_dictionary.h, the one source), then the FSW's own tighter limits:
//                    SET_MODE's mode <= max_mode, THRUSTER_ON's duration <= max_burn_s;
//   exec_time_ns     after now + min_lead, and at most max_lead ahead;
//   queue            at most max_queue pending commands.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "satsim/link/telecommand_dictionary.h"
#include "satsim/link/telecommand_frame.h"

namespace satsim::fsw {

// The frame and the dictionary's ids: the wire format shared with the ground (link/).
using link::TcCommand;
using link::TcFrame;
using link::TcName;
using link::TelecommandCrc32;

struct TcVerdict {
  bool accepted = false;
  std::string reason;   // empty when accepted
};

class TelecommandQueue {
 public:
  struct Limits {
    int64_t min_lead_ns = 0;                         // exec time strictly after now + this
    int64_t max_lead_ns = 400LL * 86400 * 1000000000;   // at most this far ahead
    size_t max_queue = 256;
    int max_mode = 8;                                // the largest FswMode value (FSW_ORBIT_BURN)
    double max_burn_s = 6 * 3600;
    uint32_t sequence_window = 1024;                 // a number may run ahead of the last accepted by this much
  };
  TelecommandQueue() = default;
  explicit TelecommandQueue(const Limits& limits) : limits_(limits) {}

  // Validates and, when accepted, queues the frame by execution time (ties: sequence order).
  TcVerdict Submit(const TcFrame& f, int64_t now_ns);
  // The queued frames due at `now_ns` (exec_time <= now), in execution order, removed from the queue.
  std::vector<TcFrame> TakeDue(int64_t now_ns);

  size_t pending() const { return queue_.size(); }
  // The execution time of the first queued frame (INT64_MAX when the queue is empty).
  int64_t next_exec_ns() const { return queue_.empty() ? INT64_MAX : queue_.begin()->first.first; }
  uint32_t last_sequence() const { return last_sequence_; }
  uint64_t accepted() const { return accepted_; }
  uint64_t rejected() const { return rejected_; }

 private:
  std::string Check(const TcFrame& f, int64_t now_ns) const;
  Limits limits_;
  std::multimap<std::pair<int64_t, uint32_t>, TcFrame> queue_;
  uint32_t last_sequence_ = 0;
  bool any_ = false;
  uint64_t accepted_ = 0, rejected_ = 0;
};

}  // namespace satsim::fsw
