// The executables that host nodes: satsim-plant, satsim-devices, satsim-fsw, satsim-ground.
// One source; the executable's name (SATSIM_EXECUTABLE) says which node kinds it may host.
//   satsim-<kind> --scenario FILE --process NAME [--out DIR]
// The nodes hosted are those of the scenario whose `process` is NAME.
#include <cstdlib>
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>

#include <csignal>
#include <set>

#include "satsim/nodes/registry.h"
#include "satsim/runtime/dds_bus.h"
#include "satsim/runtime/host.h"
#include "satsim/runtime/log.h"

#ifndef SATSIM_EXECUTABLE
#error "SATSIM_EXECUTABLE must name the executable"
#endif

using namespace satsim;

#ifndef SATSIM_NODE_MAIN
#define SATSIM_NODE_MAIN main   // satsim-ground renames it: its own main adds the planner's commands
#endif

namespace {
void OnStopSignal(int sig) { runtime::RequestStop(sig); }
}  // namespace

int SATSIM_NODE_MAIN(int argc, char** argv) {
  // Die with the launcher, whatever happens to it.
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  // SIGTERM (the launcher's stop, docker stop, compose): the host ends the run, the nodes close their files
  // and the status is written (docs/reliability.md).
  std::signal(SIGTERM, OnStopSignal);
  std::signal(SIGINT, OnStopSignal);
  CLI::App app{std::string(SATSIM_EXECUTABLE) + ": hosts satsim nodes of one process over DDS"};
  std::string scenario_path, process, out_dir;
  app.add_option("--scenario", scenario_path, "scenario YAML file")->required();
  app.add_option("--process", process, "the scenario's process name to host")->required();
  app.add_option("--out", out_dir, "the run's output folder");
  CLI11_PARSE(app, argc, argv);

  runtime::InitLogging(std::string(SATSIM_EXECUTABLE) + ":" + process);
  try {
    runtime::LingerRequested();   // (a bad SATSIM_LINGER is refused now, not after the run)
    const runtime::Scenario scenario = runtime::LoadScenario(scenario_path);
    // The structure from the kinds' declarations; only this process's nodes are built (their fields
    // checked): what the host knows of the others comes from their declarations.
    std::vector<runtime::NodeDeclaration> declared = nodes::ValidateWiring(scenario);
    std::set<std::string> local;
    for (const auto& spec : scenario.nodes) {
      if (spec.process != process) continue;
      const std::string exe = nodes::ExecutableForKind(spec.kind);
      if (exe != SATSIM_EXECUTABLE) {
        spdlog::error("node '{}' of kind '{}' runs in {}, not in {}", spec.name, spec.kind, exe, SATSIM_EXECUTABLE);
        return 2;
      }
      local.insert(spec.name);
    }
    if (local.empty()) {
      spdlog::error("scenario {} has no node in process '{}'", scenario_path, process);
      return 2;
    }
    std::vector<std::unique_ptr<runtime::Node>> built = nodes::MakeNodes(scenario, local);
    runtime::DdsOptions dds;
    dds.domain_id = runtime::EffectiveDomainId(scenario);
    dds.participant_name = std::string(SATSIM_EXECUTABLE) + ":" + process;
    dds.process = process;   // the run id comes from SATSIM_RUN_ID (the launcher's)
    dds.scenario = scenario.name;
    dds.fleet = scenario.fleet();   // (spacecraft partitions: dds_bus.h)
    dds.discovery = scenario.dds.discovery;
    dds.server_host = scenario.dds.server_host;
    dds.server_port = scenario.dds.server_port;
    dds.paced = scenario.mode == runtime::TimeMode::kPaced;
    // DDS Security (docs/security.md): $SATSIM_IDENTITY (the launcher's choice), else the scenario's
    // dds.security_dir/<process>.
    if (!scenario.dds.security_dir.empty()) dds.default_identity_dir = scenario.dds.security_dir + "/" + process;
    // The launcher's recorder reads a tap of every process in lockstep runs (docs/recording.md).
    if (const char* tap = std::getenv("SATSIM_RECORD_TAP"); tap && std::string(tap) == "1") dds.tap_process = process;
    if (const char* n = std::getenv("SATSIM_TAP_READERS")) dds.tap_readers = runtime::ParseIntEnv("SATSIM_TAP_READERS", n, 1, 16);
    // What the process writes in a step travels in frames, in the runs where every process does (docs/runtime.md).
    dds.frames = runtime::UsesFrames(scenario);
    int rc = 0;
    {
      runtime::DdsBus bus(dds);
      runtime::HostOptions options{process, out_dir};
      // The launcher says how many recorders read the run (satsim-record): the host waits for them at start.
      if (const char* rec = std::getenv("SATSIM_RECORDERS")) options.recorders = runtime::ParseIntEnv("SATSIM_RECORDERS", rec, 0, 16);
      runtime::Host host(scenario, std::move(declared), std::move(built), bus, options);
      rc = host.Run();
      // The tap's last batch reaches the recorder before the process ends. After a failure the recording is
      // of a failed run anyway: do not keep the launcher waiting for a recorder that may itself be stuck.
      if (!bus.FinishTap(rc == 0 ? 60 : 3)) spdlog::warn("the recording may miss this process's last samples");
      try {
        host.WriteStatus(rc);
      } catch (const std::exception& e) {
        spdlog::error("cannot write the process status: {}", e.what());
        return rc == 0 ? 1 : rc;
      }
    }   // (the participant leaves the domain here: a recorder waiting for its writers to go sees it)
    runtime::LingerUntilStopped();   // (docker-compose: until the verdict service has judged the run)
    spdlog::info("exit {}", rc);
    return rc;
  } catch (const runtime::ScenarioError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("fatal: {}", e.what());
    return 1;
  }
}
