#include "recording_commands.h"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "recording.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/host.h"
#include "satsim/runtime/inprocess_bus.h"
#include "satsim/runtime/log.h"
#include "supervisor.h"

namespace satsim::launcher {

namespace fs = std::filesystem;

// satsim info FILE: what a recording holds.
int PrintInfo(const std::string& file) {
  try {
    const recorder::RecordingReader r(file);
    std::printf("%s: recording of '%s' (%s), epoch %s, domain %s\n", file.c_str(), r.Meta("scenario").c_str(),
                r.Meta("scenario_file").c_str(), r.Meta("epoch_utc").c_str(), r.Meta("domain_id").c_str());
    std::printf("%-40s %-36s %-8s %10s %14s %14s %10s\n", "topic", "type", "qos", "messages", "first [s]", "last [s]",
                "rate [Hz]");
    uint64_t total = 0;
    for (const auto& t : r.Topics()) {
      const auto s = r.Stats(t.id);
      total += s.count;
      const double span = (s.last_ns - s.first_ns) * 1e-9;
      std::printf("%-40s %-36s %-8s %10llu %14.3f %14.3f %10.3f\n", t.name.c_str(), t.type_name.c_str(), t.qos.c_str(),
                  static_cast<unsigned long long>(s.count), s.first_ns * 1e-9, s.last_ns * 1e-9,
                  span > 0 && s.count > 1 ? (s.count - 1) / span : 0.0);
    }
    std::printf("%llu messages\n", static_cast<unsigned long long>(total));
    if (!r.indexed()) {
      std::printf("no index by topic and time: the recorder did not close the file (killed?); reading works, slower\n");
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim info: %s\n", e.what());
    return 2;
  }
}

// The scenario's figures: each gnuplot script runs with `dir` set to the run's folder and writes PNGs to
// DIR/plots/. A failing script is reported; the run's result stands.
void MakePlots(const runtime::Scenario& sc, const std::string& dir) {
  if (sc.plots.empty()) return;
  std::error_code ec;
  fs::create_directories(dir + "/plots", ec);
  for (const auto& script : sc.plots) {
    const std::string log = dir + "/logs/plot-" + fs::path(script).stem().string() + ".log";
    // (No shell: gnuplot gets its arguments as they are. In its single-quoted string a quote is doubled.)
    std::string quoted;
    for (char c : fs::absolute(dir).string()) quoted += c == '\'' ? std::string("''") : std::string(1, c);
    const pid_t pid = Spawn("/usr/bin/gnuplot", {"-e", "dir='" + quoted + "'", script}, log);
    int status = 0;
    waitpid(pid, &status, 0);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      std::printf("  plots: %s -> %s/plots/\n", script.c_str(), dir.c_str());
    } else {
      std::printf("  plots: %s FAILED (see %s)\n", script.c_str(), log.c_str());
    }
  }
}

// satsim plot DIR: the scenario's figures from the run's recording. The nodes that only consume (the
// evaluators, which write the figures' data) run again in this process, fed by a replay of every other
// node from DIR/record.db; then the scenario's gnuplot scripts run. Their metrics are compared with the
// run's summary.json.
int PlotFromRecording(const std::string& dir, std::string scenario_path) {
  const std::string db = dir + "/record.db";
  try {
    std::string recorded_scenario;
    {
      const recorder::RecordingReader rec(db);
      recorded_scenario = rec.Meta("scenario_file");
    }
    if (scenario_path.empty()) scenario_path = recorded_scenario;
    runtime::Scenario sc = runtime::LoadScenario(scenario_path);
    nodes::ValidateScenario(sc);
    runtime::Scenario replayed = sc;
    replayed.nodes.clear();
    std::vector<std::string> producers, sinks;
    std::set<std::string> names;
    const std::vector<runtime::NodeDeclaration> declared = nodes::DeclareAllNodes(sc);
    for (const auto& d : declared) {
      names.insert(d.name);
      const bool writes = std::any_of(d.ports.begin(), d.ports.end(),
                                      [](const runtime::PortDecl& p) { return p.direction == runtime::PortDecl::kOut; });
      (writes ? producers : sinks).push_back(d.name);
    }
    runtime::NodeSpec rp;
    rp.name = names.count("replay") ? "recording" : "replay";
    rp.kind = "replay";
    rp.process = "inprocess";
    rp.config["name"] = rp.name;
    rp.config["kind"] = rp.kind;
    rp.config["file"] = fs::absolute(db).string();
    for (const auto& p : producers) rp.config["nodes"].push_back(p);
    replayed.nodes.push_back(rp);
    for (const auto& spec : sc.nodes) {
      if (std::find(sinks.begin(), sinks.end(), spec.name) != sinks.end()) replayed.nodes.push_back(spec);
    }
    fs::create_directories(dir + "/logs");
    runtime::InitLogging("satsim:plot", dir + "/logs/plot.log", spdlog::level::info);
    std::printf("%s: replaying %zu node(s) from %s into %zu evaluator(s)\n", sc.name.c_str(), producers.size(),
                db.c_str(), sinks.size());
    if (!sinks.empty()) {
      runtime::InProcessBus bus;
      std::set<std::string> all;
      for (const auto& n : replayed.nodes) all.insert(n.name);
      std::vector<std::unique_ptr<runtime::Node>> built;
      for (const auto& spec : replayed.nodes) built.push_back(nodes::MakeNode(spec, replayed));
      runtime::Host host(replayed, std::move(built), all, bus, {"plot", dir});
      const int rc = host.Run();
      if (rc != 0) throw std::runtime_error("the replay failed: " + host.abort_reason());
      nlohmann::json run_metrics = nlohmann::json::object();
      std::ifstream sf(dir + "/summary.json");
      if (sf) run_metrics = nlohmann::json::parse(sf, nullptr, false).value("metrics", nlohmann::json::object());
      int differ = 0, compared = 0;
      for (const auto& sink : sinks) {
        for (auto& [k, v] : host.reports().at(sink).metrics.items()) {
          const bool same = !run_metrics.contains(k) || run_metrics[k] == v;
          if (run_metrics.contains(k)) ++compared;
          differ += !same;
          std::printf("  %-32s %s%s\n", k.c_str(), v.dump().c_str(),
                      same ? "" : ("   (the run's summary.json: " + run_metrics[k].dump() + ")").c_str());
        }
      }
      std::printf("  metrics: %d of %d equal to the run's summary.json\n", compared - differ, compared);
    }
    MakePlots(sc, dir);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim plot: %s\n", e.what());
    return 2;
  }
}


}  // namespace satsim::launcher
