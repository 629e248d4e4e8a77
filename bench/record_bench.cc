// satsim-bench-record: sustained messages per second the recorder keeps without loss.
//   satsim-bench-record [--rates 1000,5000,10000,20000,0] [--seconds 3] [--domain 49] [--best-effort | --taps]
// Starts satsim-record (for scenarios/tumble.yaml's topics) and one writer of small messages
// (MagnetometerMeasurement, 92 bytes of CDR) on satsim/dev/magnetometer/meas, RELIABLE KEEP_ALL as in
// lockstep runs. For each asked rate (0 = as fast as the writer goes) it writes for --seconds, waits for
// the recorder's acknowledgements, and afterwards counts what landed in the file, per batch. With --taps the
// writer's process taps its writes (as the launcher's lockstep runs do) and the recorder reads the tap.
// The 1 Hz lockstep figures come from real runs: `satsim run` + `satsim info` (docs/recording.md).
#include <CLI/CLI.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <thread>

#include "recording.h"
#include "satsim/runtime/dds_bus.h"
#include "satsim/runtime/log.h"
#include "satsim/runtime/message_traits.h"
#include "satsim/runtime/topics.h"

using namespace satsim;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

int main(int argc, char** argv) {
  CLI::App app{"satsim-bench-record: recorder throughput without loss"};
  std::string rates_arg = "1000,5000,10000,20000,0";
  double seconds = 3;
  int domain = 49;
  std::string source_dir = SATSIM_SOURCE_DIR_DEFAULT;
  app.add_option("--rates", rates_arg, "messages per second to try (0 = as fast as possible)");
  app.add_option("--seconds", seconds, "length of each batch [s]")->check(CLI::PositiveNumber);
  app.add_option("--domain", domain, "DDS domain");
  app.add_option("--source-dir", source_dir, "repository (for scenarios/tumble.yaml)");
  bool best_effort = false, taps = false;
  auto* be = app.add_flag("--best-effort", best_effort, "a best-effort recorder reading the topic");
  app.add_flag("--taps", taps, "the writer's process taps its writes and the recorder reads the tap (lockstep runs)")
      ->excludes(be);
  CLI11_PARSE(app, argc, argv);
  runtime::InitLogging("satsim-bench-record");
  std::vector<double> rates;
  std::stringstream ss(rates_arg);
  for (std::string r; std::getline(ss, r, ',');) rates.push_back(std::stod(r));

  const fs::path dir = fs::temp_directory_path() / ("satsim-bench-record-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string db = (dir / "record.db").string();
  const std::string bin = fs::canonical("/proc/self/exe").parent_path().string();
  setenv("SATSIM_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  const pid_t rec = fork();
  if (rec == 0) {
    const std::string scenario = source_dir + "/scenarios/tumble.yaml";
    execl((bin + "/satsim-record").c_str(), "satsim-record", "--scenario", scenario.c_str(), "--out", db.c_str(),
          best_effort ? "--best-effort" : taps ? "--taps" : static_cast<char*>(nullptr), static_cast<char*>(nullptr));
    _exit(127);
  }
  runtime::DdsOptions opt;
  opt.domain_id = domain;
  opt.participant_name = "bench-writer";
  if (taps) opt.tap_process = "devices";   // the magnetometer's process in tumble.yaml
  runtime::DdsBus bus(opt);
  auto writer = bus.CreateWriter(topics::kMagnetometerMeas,
                                 runtime::MessageTraits<msg::MagnetometerMeasurement>::Ops(), runtime::QosKind::kData);
  // The tap's batches wait for the recorder's match: nothing written before it is lost.
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (!taps && writer->matched() < 1 && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!taps && writer->matched() < 1) {
    std::fprintf(stderr, "the recorder did not match within 30 s\n");
    kill(rec, SIGKILL);
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));

  struct Batch {
    double asked, achieved, flush_s;
    uint64_t sent;
    int64_t t0_ns, t1_ns;
  };
  std::vector<Batch> batches;
  msg::MagnetometerMeasurement m;
  m.spacecraft_id(1);
  m.header().source_node("magnetometer");
  m.valid(true);
  uint64_t seq = 0;
  for (double rate : rates) {
    Batch b{rate, 0, 0, 0, static_cast<int64_t>(seq) * 1000, 0};
    const auto start = Clock::now();
    const auto end = start + std::chrono::duration<double>(seconds);
    for (auto now = start; now < end; now = Clock::now()) {
      if (rate > 0) {
        std::this_thread::sleep_until(start + std::chrono::duration<double>(static_cast<double>(b.sent) / rate));
      }
      m.header().step(seq);
      m.header().sim_time_ns(static_cast<int64_t>(seq) * 1000);
      m.b_meas_B()[0] = static_cast<double>(seq);
      writer->Write(&m);
      ++seq;
      ++b.sent;
    }
    const auto written = Clock::now();
    b.achieved = b.sent / std::chrono::duration<double>(written - start).count();
    writer->Flush(60.0);
    b.flush_s = std::chrono::duration<double>(Clock::now() - written).count();
    b.t1_ns = static_cast<int64_t>(seq) * 1000 - 1;
    batches.push_back(b);
  }
  if (taps && !bus.FinishTap(60)) std::fprintf(stderr, "the recorder did not acknowledge every tap batch\n");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  kill(rec, SIGTERM);
  int status = 0;
  waitpid(rec, &status, 0);

  const recorder::RecordingReader r(db);
  int64_t topic = 0;
  for (const auto& t : r.Topics()) {
    if (t.name == topics::kMagnetometerMeas) topic = t.id;
  }
  // written/s: the writer's rate while writing; received/s: what reached the recorder per second of its
  // receive clock (first to last message of the batch; with --taps the write times, so = written/s);
  // acked after: the wait for the last acknowledgement (with --taps none: the writer has no recorder reader).
  std::printf("%-12s %10s %12s %12s %12s %8s %14s\n", "asked [1/s]", "sent", "written/s", "received/s", "recorded",
              "lost", "acked after [s]");
  for (const auto& b : batches) {
    uint64_t n = 0;
    int64_t first = INT64_MAX, last = 0;
    r.ForEach(topic, b.t0_ns, b.t1_ns, [&](const recorder::MessageRow& m) {
      ++n;
      first = std::min(first, m.recv_wall_ns);
      last = std::max(last, m.recv_wall_ns);
    });
    const double span = (last - first) * 1e-9;
    std::printf("%-12s %10llu %12.0f %12.0f %12llu %8lld %14.2f\n",
                b.asked > 0 ? std::to_string(static_cast<int>(b.asked)).c_str() : "max",
                static_cast<unsigned long long>(b.sent), b.achieved, span > 0 ? (n - 1) / span : 0.0,
                static_cast<unsigned long long>(n), static_cast<long long>(b.sent) - static_cast<long long>(n), b.flush_s);
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  return 0;
}
