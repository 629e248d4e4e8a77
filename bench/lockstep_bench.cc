// Lockstep benchmark: the bare DDS limit and the lockstep step rate of tumble.yaml, in one run.
//
//   satsim-bench-lockstep [--scenario scenarios/tumble.yaml] [--steps 5000] [--rounds 3]
//
// 1. Bare chain: three processes (plant, device, fsw roles) pass one small message around
//    plant -> device -> fsw -> device -> plant with no other work, over the project's DDS profile
//    (RELIABLE, KEEP_ALL, the same QoS as the lockstep data); a waiting thread of each process answers each
//    hop, as satsim's host did up to session 24. Reports steps/s and the round trip. Issue 24's ratios use it.
// 2. The same chain answered on the thread that delivers each message (Fast DDS's receiver), as the host's step
//    loop now runs (docs/runtime.md "The host on the delivering thread"): one hand-over between threads per hop
//    instead of two, the nearer DDS limit.
// 3. Lockstep: `satsim run SCENARIO` distributed (plant, device, fsw processes); reports the step
//    loop's rate from summary.json (start-up excluded).
// Prints all three and the ratios.
#include <CLI/CLI.hpp>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "satsim/runtime/dds_bus.h"
#include "satsim/runtime/message_traits.h"

using namespace satsim;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

namespace {

// Counts received samples of one hop and remembers the last sequence number.
class Counter final : public runtime::SampleSink {
 public:
  explicit Counter(runtime::Bus& bus) : bus_(bus) {}
  void OnSample(const void* s) override {
    const auto& m = *static_cast<const msg::MagnetorquerActuation*>(s);
    const auto k = static_cast<int64_t>(m.header().step());
    // (The chain answered on delivery: the next hop is written here, on the delivering thread, before a waiting
    // thread hears of this one: the last is sent before the process ends.)
    if (armed.load()) answer(k);
    {
      std::lock_guard<std::mutex> l(bus_.mutex());
      last = std::max(last, k);
    }
    bus_.cv().notify_all();
  }
  int64_t last = -1;
  // Set `answer`, then `armed` (deliveries may already come: one before it is armed is only counted).
  std::function<void(int64_t)> answer;
  std::atomic<bool> armed{false};

 private:
  runtime::Bus& bus_;
};

bool WaitFor(runtime::Bus& bus, Counter& c, int64_t seq, double timeout_s = 10.0) {
  std::unique_lock<std::mutex> l(bus.mutex());
  return bus.cv().wait_for(l, std::chrono::duration<double>(timeout_s), [&] { return c.last >= seq; });
}

bool WaitMatched(runtime::Bus& bus, const std::vector<runtime::BusWriter*>& ws, const std::vector<runtime::BusReader*>& rs) {
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  while (Clock::now() < deadline) {
    bool ok = true;
    for (auto* w : ws) ok &= w->matched() >= 1;
    for (auto* r : rs) ok &= r->matched() >= 1;
    if (ok) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// role: 0 plant (a out, d in), 1 device (a in -> b out, c in -> d out), 2 fsw (b in -> c out)
int RunRole(int role, int domain, int steps, const std::string& result_file, bool relay) {
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  runtime::DdsOptions o;
  o.domain_id = domain;
  o.participant_name = std::string("satsim-bench-chain:") + (role == 0 ? "plant" : role == 1 ? "device" : "fsw");
  runtime::DdsBus bus(o);
  const auto& ops = runtime::MessageTraits<msg::MagnetorquerActuation>::Ops();
  auto topic = [](const char* n) { return std::string("satsim/bench/") + n; };
  // (Before the readers, so that they go first: a late delivery reaches nothing gone. The answered chain's state
  // too: its answers run on the delivering threads.)
  Counter in1(bus), in2(bus);
  const int warmup = 500;
  const int64_t total = warmup + steps;
  std::vector<double> rtt;
  Clock::time_point t0{};
  std::vector<Clock::time_point> sent(relay ? static_cast<size_t>(total) : 0);
  int64_t expected = 0;   // (the answered chain's plant: a repeated first message starts no second chain)
  std::vector<std::unique_ptr<runtime::BusWriter>> ws;
  std::vector<std::unique_ptr<runtime::BusReader>> rs;
  runtime::BusWriter *out1 = nullptr, *out2 = nullptr;
  const auto K = runtime::QosKind::kData;
  if (role == 0) {
    ws.push_back(bus.CreateWriter(topic("a"), ops, K)); out1 = ws.back().get();
    rs.push_back(bus.CreateReader(topic("d"), ops, K, &in1));
  } else if (role == 1) {
    rs.push_back(bus.CreateReader(topic("a"), ops, K, &in1));
    rs.push_back(bus.CreateReader(topic("c"), ops, K, &in2));
    ws.push_back(bus.CreateWriter(topic("b"), ops, K)); out1 = ws.back().get();
    ws.push_back(bus.CreateWriter(topic("d"), ops, K)); out2 = ws.back().get();
  } else {
    rs.push_back(bus.CreateReader(topic("b"), ops, K, &in1));
    ws.push_back(bus.CreateWriter(topic("c"), ops, K)); out1 = ws.back().get();
  }
  std::vector<runtime::BusWriter*> wp;
  std::vector<runtime::BusReader*> rp;
  for (auto& w : ws) wp.push_back(w.get());
  for (auto& r : rs) rp.push_back(r.get());
  if (!WaitMatched(bus, wp, rp)) return 3;
  msg::MagnetorquerActuation m;
  m.header().source_node("bench");
  if (relay) {
    const auto write = [](runtime::BusWriter* w, int64_t k) {
      msg::MagnetorquerActuation a;
      a.header().source_node("bench");
      a.header().step(static_cast<uint64_t>(k));
      w->Write(&a);
    };
    if (role == 0) {
      in1.answer = [&, write](int64_t k) {
        if (k != expected) return;
        ++expected;
        if (k >= warmup) rtt.push_back(std::chrono::duration<double, std::micro>(Clock::now() - sent[k]).count());
        if (k + 1 >= total) return;
        if (k + 1 == warmup) t0 = Clock::now();
        sent[k + 1] = Clock::now();
        write(out1, k + 1);
      };
      in1.armed = true;
      // (The first message may reach a reader not matched yet: repeated until the chain answers, as below.)
      sent[0] = Clock::now();
      write(out1, 0);
      for (int tries = 0; !WaitFor(bus, in1, 0, 0.1) && tries < 100; ++tries) write(out1, 0);
      if (!WaitFor(bus, in1, total - 1, 60.0)) return 4;
    } else {
      in1.answer = [&, write](int64_t k) { write(out1, k); };
      if (role == 1) in2.answer = [&, write](int64_t k) { write(out2, k); };
      in1.armed = true;
      in2.armed = role == 1;
      if (!WaitFor(bus, role == 1 ? in2 : in1, total - 1, 90.0)) return 4;
    }
  }
  for (int64_t k = 0; !relay && k < warmup + steps; ++k) {
    m.header().step(static_cast<uint64_t>(k));
    if (role == 0) {
      if (k == warmup) t0 = Clock::now();
      const auto s = Clock::now();
      out1->Write(&m);
      // The first message may reach a reader that has not matched this writer yet (VOLATILE):
      // repeat it until the chain answers.
      for (int tries = 0; k == 0 && !WaitFor(bus, in1, 0, 0.1) && tries < 100; ++tries) out1->Write(&m);
      if (!WaitFor(bus, in1, k)) return 4;
      if (k >= warmup) rtt.push_back(std::chrono::duration<double, std::micro>(Clock::now() - s).count());
    } else if (role == 1) {
      if (!WaitFor(bus, in1, k)) return 4;
      out1->Write(&m);
      if (!WaitFor(bus, in2, k)) return 4;
      out2->Write(&m);
    } else {
      if (!WaitFor(bus, in1, k)) return 4;
      out1->Write(&m);
    }
  }
  if (role == 0) {
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    std::sort(rtt.begin(), rtt.end());
    std::ofstream(result_file) << nlohmann::json{{"steps_per_second", steps / wall},
                                                 {"chain_p50_us", rtt[rtt.size() / 2]},
                                                 {"chain_p99_us", rtt[rtt.size() * 99 / 100]}}
                                      .dump();
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  return 0;
}

std::string SelfPath() { return fs::read_symlink("/proc/self/exe").string(); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"satsim lockstep benchmark: bare DDS chain vs the lockstep loop"};
  std::string scenario = "scenarios/tumble.yaml";
  int steps = 5000, role = -1, domain = 0, rounds = 3;
  bool relay = false;
  std::string result;
  app.add_option("--scenario", scenario, "scenario run distributed for the lockstep figure");
  app.add_option("--steps", steps, "chain round trips to time");
  app.add_option("--rounds", rounds, "alternating rounds of both measurements (medians reported)");
  app.add_option("--role", role)->group("");
  app.add_option("--domain", domain)->group("");
  app.add_option("--result", result)->group("");
  app.add_flag("--relay", relay)->group("");
  CLI11_PARSE(app, argc, argv);
  if (role >= 0) return RunRole(role, domain, steps, result, relay);

  const char* env_domain = std::getenv("SATSIM_DOMAIN_ID");
  domain = env_domain ? std::atoi(env_domain) : 27;
  const std::string tmp = fs::temp_directory_path() / ("satsim-bench-" + std::to_string(getpid()));
  fs::create_directories(tmp);
  const std::string bin = fs::path(SelfPath()).parent_path().string();
  // The machine is shared and noisy: alternate the two measurements and report medians.
  std::vector<double> bare, relayed, lock, p50, relayed_p50;
  // One run of the bare chain's three processes: its figures, or null if a process failed.
  const auto chain_run = [&](bool relay_hops) {
    const std::string result_file = tmp + "/chain.json";
    std::vector<pid_t> pids;
    for (int r = 0; r < 3; ++r) {
      const pid_t pid = fork();
      if (pid == 0) {
        const std::string self = SelfPath();
        execl(self.c_str(), self.c_str(), "--role", std::to_string(r).c_str(), "--domain",
              std::to_string(domain).c_str(), "--steps", std::to_string(steps).c_str(), "--result",
              result_file.c_str(), relay_hops ? "--relay" : nullptr, nullptr);
        _exit(127);
      }
      pids.push_back(pid);
    }
    int failures = 0;
    for (pid_t p : pids) {
      int st = 0;
      waitpid(p, &st, 0);
      if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) ++failures;
    }
    if (failures) {
      std::fprintf(stderr, "bare chain%s failed (%d processes)\n", relay_hops ? " (relayed)" : "", failures);
      return nlohmann::json();
    }
    return nlohmann::json::parse(std::ifstream(result_file));
  };
  for (int round = 0; round < rounds; ++round) {
    const auto chain = chain_run(false);
    const auto relayed_chain = chain_run(true);
    if (chain.is_null() || relayed_chain.is_null()) return 1;
    const std::string run_dir = tmp + "/run";
    const std::string cmd = "SATSIM_DOMAIN_ID=" + std::to_string(domain) + " " + bin + "/satsim run " + scenario +
                            " --out " + run_dir + " > " + tmp + "/run.txt 2>&1";
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "lockstep run failed: see %s/run.txt\n", tmp.c_str());
      return 1;
    }
    const auto summary = nlohmann::json::parse(std::ifstream(run_dir + "/summary.json"));
    bare.push_back(chain["steps_per_second"]);
    p50.push_back(chain["chain_p50_us"]);
    relayed.push_back(relayed_chain["steps_per_second"]);
    relayed_p50.push_back(relayed_chain["chain_p50_us"]);
    lock.push_back(summary["loop_steps_per_second"]);
    std::printf("round %d: bare chain %.0f steps/s (round trip p50 %.0f us, p99 %.0f us), answered on delivery %.0f "
                "steps/s (p50 %.0f us), lockstep %.0f steps/s, ratio %.2f (to the chain answered on delivery %.2f)\n",
                round + 1, bare.back(), p50.back(), chain["chain_p99_us"].get<double>(), relayed.back(),
                relayed_p50.back(), lock.back(), lock.back() / bare.back(), lock.back() / relayed.back());
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::printf("bare DDS chain (plant->device->fsw->device->plant, %d round trips): median %.0f steps/s, "
              "round trip p50 %.0f us\n",
              steps, median(bare), median(p50));
  std::printf("the same chain answered on the delivering thread: median %.0f steps/s, round trip p50 %.0f us\n",
              median(relayed), median(relayed_p50));
  std::printf("lockstep loop (%s distributed, plant + device + fsw): median %.0f steps/s\n", scenario.c_str(),
              median(lock));
  // (Issue 24's targets: the tumble loop >= 0.9 of the bare chain, the default scenario's >= 0.5.)
  const bool tumble = scenario.find("tumble") != std::string::npos;
  std::printf("ratio of medians lockstep / bare: %.2f (target >= %s)\n", median(lock) / median(bare),
              tumble ? "0.9, tumble" : "0.5, the default scenario");
  std::printf("ratio of medians lockstep / the chain answered on the delivering thread: %.2f\n",
              median(lock) / median(relayed));
  fs::remove_all(tmp);
  return 0;
}
