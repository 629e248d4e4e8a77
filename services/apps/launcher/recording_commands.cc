#include "recording_commands.h"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "recording.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/host.h"
#include "satsim/runtime/inprocess_bus.h"
#include "satsim/runtime/log.h"
#include "satsim/runtime/raw_sample.h"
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
    // A fleet's recording (meta 'spacecraft'): the messages of each spacecraft, by the key of every sample.
    const nlohmann::json fleet = nlohmann::json::parse(r.Meta("spacecraft").empty() ? "null" : r.Meta("spacecraft"),
                                                       nullptr, false);
    if (fleet.is_object()) {
      std::map<uint16_t, uint64_t> per_id;
      for (const auto& t : r.Topics()) {
        if (t.qos == "clock") continue;   // (the step protocol carries no spacecraft)
        r.ForEach(t.id, INT64_MIN, INT64_MAX, [&](const recorder::MessageRow& m) {
          ++per_id[runtime::ReadRawHeader(m.payload.data(), m.payload.size()).spacecraft_id];
        });
      }
      for (const auto& kv : fleet.items()) {
        const uint16_t id = kv.value().is_number_unsigned() ? kv.value().get<uint16_t>() : 0;
        std::printf("spacecraft %-12s id %-5u %10llu messages\n", kv.key().c_str(), id,
                    static_cast<unsigned long long>(per_id[id]));
        per_id.erase(id);
      }
      for (const auto& [id, n] : per_id) {
        std::printf("spacecraft id %-5u (not in the fleet) %10llu messages\n", id, static_cast<unsigned long long>(n));
      }
    }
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
namespace {
// (No shell: gnuplot gets its arguments as they are. In its single-quoted string a quote is doubled.)
std::string GnuplotQuoted(const std::string& s) {
  std::string quoted;
  for (char c : s) quoted += c == '\'' ? std::string("''") : std::string(1, c);
  return "'" + quoted + "'";
}

// One script with `dir` = plot_dir (its figures go to plot_dir/plots/), logged in log_dir/logs/.
bool RunPlot(const std::string& script, const std::string& plot_dir, const std::string& log_name,
             const std::string& log_dir, const std::vector<std::string>& extra) {
  std::error_code ec;
  fs::create_directories(plot_dir + "/plots", ec);
  const std::string log = log_dir + "/logs/" + log_name + ".log";
  std::vector<std::string> args = {"-e", "dir=" + GnuplotQuoted(fs::absolute(plot_dir).string())};
  for (const auto& e : extra) args.insert(args.end(), {"-e", e});
  args.push_back(script);
  const pid_t pid = Spawn("/usr/bin/gnuplot", args, log);
  int status = 0;
  waitpid(pid, &status, 0);
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (ok) {
    std::printf("  plots: %s -> %s/plots/\n", script.c_str(), plot_dir.c_str());
  } else {
    std::printf("  plots: %s FAILED (see %s)\n", script.c_str(), log.c_str());
  }
  return ok;
}
}  // namespace

void MakePlots(const runtime::Scenario& sc, const std::string& dir) {
  for (const auto& script : sc.plots) {
    const std::string stem = fs::path(script).stem().string();
    if (!sc.fleet()) {
      RunPlot(script, dir, "plot-" + stem, dir, {});
      continue;
    }
    for (const auto& c : sc.spacecraft) RunPlot(script, dir + "/" + c.name, "plot-" + stem + "-" + c.name, dir, {});
  }
  std::string names;
  for (const auto& c : sc.spacecraft) names += (names.empty() ? "" : " ") + c.name;
  for (const auto& script : sc.fleet_plots) {
    RunPlot(script, dir, "plot-" + fs::path(script).stem().string(), dir, {"spacecraft=" + GnuplotQuoted(names)});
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
    rp.path = "nodes." + rp.name;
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
      nlohmann::json summary = nlohmann::json::object();
      std::ifstream sf(dir + "/summary.json");
      if (sf) summary = nlohmann::json::parse(sf, nullptr, false);
      if (!summary.is_object()) summary = nlohmann::json::object();
      int differ = 0, compared = 0;
      for (const auto& sink : sinks) {
        // (A fleet's spacecraft node: its spacecraft's metrics_by_spacecraft entry.)
        const runtime::NodeSpec* spec = sc.FindNode(sink);
        nlohmann::json run_metrics = summary.value("metrics", nlohmann::json::object());
        if (spec && !spec->spacecraft.empty()) {
          run_metrics = summary.value("metrics_by_spacecraft", nlohmann::json::object())
                            .value(spec->spacecraft, nlohmann::json::object());
        }
        if (!run_metrics.is_object()) run_metrics = nlohmann::json::object();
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
