// The recording tap of a node process (DdsBus::Tap; a private header of dds_bus.cc): its writers hand it a
// copy of each sample as serialized, and a thread of its own ships what has gathered as one TapBatch to the
// recorder every period (docs/recording.md).
#pragma once

#include <spdlog/spdlog.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "satsim/runtime/dds_bus.h"
#include "satsim/runtime/message_traits.h"

namespace satsim::runtime {

// The recording tap of a node process (DdsOptions::tap_process): the writers hand it a copy of each sample
// as serialized; a thread of its own writes what has gathered as one TapBatch every period.
class DdsBus::Tap {
 public:
  Tap(std::unique_ptr<BusWriter> writer, std::string process, double period_s, int readers = 1)
      : writer_(std::move(writer)), process_(std::move(process)), readers_(readers),
        period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(period_s))),
        thread_([this] { Loop(); }) {}
  ~Tap() { Finish(1.0); }

  // A tapped writer's topic: its index in the batches' topic lists (a topic two writers share is listed once).
  uint16_t AddTopic(const std::string& topic, const char* type_name, QosKind qos) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = std::find_if(topics_.begin(), topics_.end(), [&](const msg::TapTopic& t) { return t.topic() == topic; });
    const auto index = static_cast<uint16_t>(it - topics_.begin());
    if (it == topics_.end()) {
      msg::TapTopic t;
      t.topic(topic);
      t.type_name(type_name);
      t.qos(QosKindName(qos));
      topics_.push_back(t);
    }
    return index;
  }

  // On the writer's thread, right after its write: the copy waits in memory for the next batch.
  void Add(uint16_t topic_index, const uint8_t* cdr, uint32_t length) {
    Captured c{topic_index, std::chrono::duration_cast<std::chrono::nanoseconds>(
                           std::chrono::system_clock::now().time_since_epoch()).count(),
               std::vector<uint8_t>(cdr, cdr + length)};
    // As the readers get it: the RTPS layer pads a payload with zeros to a multiple of 4 bytes.
    c.cdr.resize((length + 3u) & ~3u, 0);
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.push_back(std::move(c));
  }

  // The final batch, then the recorder's acknowledgement of every batch.
  bool Finish(double timeout_s) {
    // A recorder still being discovered: give it the time to match, or the final batch reaches nobody.
    const auto match_deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    const bool ever_matched = [this] {
      std::lock_guard<std::mutex> lock(mutex_);
      return matched_once_;
    }();
    // (Once matched, a recorder that has gone is not waited for.)
    const auto may_ship = [this] {
      std::lock_guard<std::mutex> lock(mutex_);
      return MayShip();
    };
    while (!ever_matched && !may_ship() && std::chrono::steady_clock::now() < match_deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (finished_) return acknowledged_;
      finished_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    acknowledged_ = writer_->matched() == 0 || writer_->Flush(timeout_s);   // no recorder left: nothing to wait for
    if (!acknowledged_) {
      spdlog::warn("recording tap: the recorder has not acknowledged every batch of process '{}' within {:.0f} s "
                   "(is satsim-record running?)", process_, timeout_s);
    }
    return acknowledged_;
  }

 private:
  struct Captured {
    uint16_t topic;
    int64_t wall_ns;
    std::vector<uint8_t> cdr;
  };

  void Loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    // (Not `while (!finished_)`: Finish may come while a batch is being shipped, and the final batch must
    // still go out. The wait returns at once when it already has.)
    while (true) {
      cv_.wait_for(lock, period_, [this] { return finished_; });
      const bool last = finished_;
      // Samples written before the recorder has matched the tap (start-up) wait for it: a batch written
      // to nobody would be lost.
      // (Only until the first match: a recorder that ends later leaves the batches to nobody, and no
      // process keeps a run's samples in memory.)
      if (!last && !MayShip()) continue;
      std::vector<Captured> batch;
      batch.swap(pending_);
      lock.unlock();
      if (!batch.empty() || last) Ship(batch, last);
      lock.lock();
      if (last) return;
    }
  }

  // Whether the first batch may go: every reader the tap was told of has matched it, or some have and the rest
  // have not within kAllReadersGrace of the first (a console that died before it matched must not keep the run's
  // samples in memory and the end waiting). Caller holds mutex_.
  static constexpr std::chrono::seconds kAllReadersGrace{5};
  // Sets matched_once_ when it says yes.
  bool MayShip() {
    if (matched_once_) return true;
    const int matched = writer_->matched();
    if (matched == 0) return false;
    if (matched < readers_) {
      const auto now = std::chrono::steady_clock::now();
      if (first_match_ == std::chrono::steady_clock::time_point{}) first_match_ = now;
      if (now - first_match_ < kAllReadersGrace) return false;
      spdlog::warn("recording tap of process '{}': {} of its {} readers matched within {} s of the first; shipping "
                   "to them", process_, matched, readers_, kAllReadersGrace.count());
    }
    matched_once_ = true;
    return true;
  }

  void Ship(std::vector<Captured>& captured, bool last) {
    msg::TapBatch b;
    b.spacecraft_id(0);
    b.header().source_node(process_);
    b.batch_seq(batches_++);
    b.first_sample(samples_);
    b.last(last);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      b.topics(topics_);
    }
    b.samples().reserve(captured.size());
    for (auto& c : captured) {
      msg::TappedSample t;
      t.topic(c.topic);
      t.wall_ns(c.wall_ns);
      t.cdr(std::move(c.cdr));
      b.samples().push_back(std::move(t));
    }
    if (!b.samples().empty()) {
      RawSample last_raw{b.samples().back().cdr()};
      const SampleHeader h = RawHeader(last_raw);
      b.header().sim_time_ns(h.sim_time_ns);
      b.header().step(h.step);
    }
    samples_ += captured.size();
    try {
      writer_->Write(&b);
    } catch (const std::exception& e) {
      spdlog::error("recording tap of process '{}': {} ({} samples not recorded)", process_, e.what(), captured.size());
    }
  }

  std::unique_ptr<BusWriter> writer_;
  const std::string process_;
  const int readers_;   // how many readers the first batch waits for (DdsOptions::tap_readers)
  const std::chrono::steady_clock::duration period_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Captured> pending_;
  std::vector<msg::TapTopic> topics_;
  bool finished_ = false;
  bool matched_once_ = false;
  std::chrono::steady_clock::time_point first_match_{};   // (MayShip's)
  bool acknowledged_ = true;
  uint64_t batches_ = 0, samples_ = 0;
  std::thread thread_;   // last: starts once the rest is built
};

}  // namespace satsim::runtime
