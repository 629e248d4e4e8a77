// satsim-replay: republishes a recording (docs/recording.md) on DDS, byte for byte.
//   satsim-replay FILE [--domain D] [--speed X | --fast] [--topics T1,T2] [--from S] [--to S]
//                 [--wait-readers N] [--wait-timeout-s S]
// Samples go out in recorded sim-time order, with the original timing scaled by --speed (1 = real
// time of the sim clock), or as fast as possible. Writers are the raw form of each recorded type with the
// recorded QoS kind, so a live system (a real flight computer, a live FSW process) sees exactly what was
// recorded. --wait-readers makes every writer wait for that many matched readers first.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <chrono>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "recording.h"
#include "satsim/runtime/dds_bus.h"
#include "satsim/runtime/log.h"
#include "satsim/runtime/message_traits.h"
#include "satsim/runtime/scenario.h"

using namespace satsim;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  CLI::App app{"satsim-replay: republish a recording on DDS"};
  std::string file, topics_arg;
  int domain = -1, wait_readers = 0;
  double speed = 1.0, from_s = 0, to_s = 1e18, wait_timeout = 30;
  bool fast = false;
  app.add_option("file", file, "recording (record.db)")->required();
  app.add_option("--domain", domain, "DDS domain (default: the recording's, or SATSIM_DOMAIN_ID)");
  app.add_option("--speed", speed, "sim seconds per wall second")->check(CLI::PositiveNumber);
  app.add_flag("--fast", fast, "as fast as possible");
  app.add_option("--topics", topics_arg, "comma-separated topic names (default: all)");
  app.add_option("--from", from_s, "first sim time [s]");
  app.add_option("--to", to_s, "last sim time [s]");
  app.add_option("--wait-readers", wait_readers, "matched readers every writer waits for");
  app.add_option("--wait-timeout-s", wait_timeout, "how long to wait for them");
  std::string run_id;
  app.add_option("--run-id", run_id,
                 "the run whose partition the replay joins (default: $SATSIM_RUN_ID, else the recording's own run id)");
  std::string identity;
  app.add_option("--identity", identity,
                 "a secured domain (docs/security.md): the identity folder to join with (default: $SATSIM_IDENTITY); "
                 "it must be allowed to write every topic replayed (--topics chooses them)");
  CLI11_PARSE(app, argc, argv);
  runtime::InitLogging("satsim-replay");
  try {
    const recorder::RecordingReader rec(file);
    std::set<std::string> wanted;
    std::stringstream ss(topics_arg);
    for (std::string t; std::getline(ss, t, ',');) {
      if (!t.empty()) wanted.insert(t);
    }
    if (domain < 0) {
      const char* env = std::getenv("SATSIM_DOMAIN_ID");
      const std::string recorded = rec.Meta("domain_id");
      domain = static_cast<int>(env ? runtime::ParseIntEnv("SATSIM_DOMAIN_ID", env, 0, 100)
                                    : runtime::ParseIntEnv(file + ": meta domain_id", recorded.c_str(), 0, 232));
    } else if (domain > 232) {
      throw std::runtime_error("--domain " + std::to_string(domain) + ": must be in 0..232");
    }
    runtime::DdsOptions dds;
    dds.domain_id = domain;
    dds.participant_name = "satsim-replay";
    // The replay is a tool of the run it joins (never one of its processes: the run's step protocol refuses
    // what it republishes of satsim/clock/*; docs/reliability.md).
    if (run_id.empty()) {
      const char* env = std::getenv("SATSIM_RUN_ID");
      run_id = env && *env ? env : rec.Meta("run_id");
    }
    dds.run_id = run_id;
    dds.identity_dir = identity;
    dds.fleet = !rec.Meta("spacecraft").empty();   // (a fleet's recording: shared writers meet every spacecraft)
    runtime::DdsBus bus(dds);
    std::map<int64_t, std::unique_ptr<runtime::BusWriter>> writers;
    std::map<int64_t, std::string> names;
    std::set<std::string> known;
    for (const auto& t : rec.Topics()) {
      known.insert(t.name);
      if (!wanted.empty() && !wanted.count(t.name)) continue;
      const runtime::TypeOps* ops = runtime::FindTypeOps(t.type_name);
      if (!ops) {
        spdlog::warn("topic {}: type {} is not known to this build: skipped", t.name, t.type_name);
        continue;
      }
      writers[t.id] = bus.CreateWriter(t.name, ops->raw_ops(), runtime::QosKindFromName(t.qos));
      names[t.id] = t.name;
    }
    for (const auto& w : wanted) {
      if (!known.count(w)) throw std::runtime_error("--topics: '" + w + "' is not in " + file);
    }
    if (wait_readers > 0) {
      const auto deadline = Clock::now() + std::chrono::duration<double>(wait_timeout);
      for (const auto& [id, w] : writers) {
        while (w->matched() < wait_readers) {
          if (Clock::now() > deadline) {
            throw std::runtime_error("no " + std::to_string(wait_readers) + " reader(s) on " + names[id] + " within " +
                                     std::to_string(wait_timeout) + " s");
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
      }
      // A writer sees its reader before the reader has matched the writer; a volatile reader drops what
      // comes before that. Give discovery the other half.
      std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    }
    const int64_t t0 = static_cast<int64_t>(from_s * 1e9), t1 = to_s >= 1e17 ? INT64_MAX : static_cast<int64_t>(to_s * 1e9);
    const auto wall0 = Clock::now();
    int64_t first = -1;
    uint64_t sent = 0;
    runtime::RawSample sample;
    rec.ForEach(0, t0, t1, [&](const recorder::MessageRow& m) {
      auto it = writers.find(m.topic_id);
      if (it == writers.end()) return;
      if (first < 0) first = m.sim_time_ns;
      if (!fast) {
        const auto due = wall0 + std::chrono::nanoseconds(static_cast<int64_t>((m.sim_time_ns - first) / speed));
        std::this_thread::sleep_until(due);
      }
      sample.cdr = m.payload;
      it->second->Write(&sample);
      ++sent;
    });
    for (auto& [id, w] : writers) w->Flush(10.0);
    spdlog::info("replayed {} messages on {} topics (domain {}, run '{}')", sent, writers.size(), domain, run_id);
    std::printf("%llu messages replayed on %zu topics\n", static_cast<unsigned long long>(sent), writers.size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim-replay: %s\n", e.what());
    return 2;
  }
}
