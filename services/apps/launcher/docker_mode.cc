#include "docker_mode.h"

#include <unistd.h>

#include "supervisor.h"

extern char** environ;

namespace satsim::launcher {

std::vector<std::string> Docker::RunArgs(const std::string& process, const std::string& exe,
                                         const std::vector<std::string>& args) const {
  std::vector<std::string> a = {"run", "--rm", "--init", "--name", Container(process), "--hostname", process,
                                "--network", network, "--label", "satsim.run=" + run_id};
  for (const auto& m : mounts) {
    a.push_back("-v");
    a.push_back(m + ":" + m);
  }
  // The run's SATSIM_* settings (domain, recorders, log level) go in; the image sets its own profile.
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e;
    if (kv.rfind("SATSIM_", 0) == 0 && kv.rfind("SATSIM_DDS_", 0) != 0 && kv.rfind("SATSIM_DISCOVERY_SERVER", 0) != 0) {
      a.push_back("-e");
      a.push_back(kv);
    }
  }
  a.push_back("-e");
  a.push_back("SATSIM_DISCOVERY_SERVER=" + Container("discovery") + ":11811");
  a.push_back("satsim:latest");
  a.push_back(exe);
  a.insert(a.end(), args.begin(), args.end());
  return a;
}

std::string Docker::CleanUpCommand() const {
  // (run_id and network are "satsim-" + a run id of [0-9A-Za-z_-] only, CheckRunId: nothing to quote.)
  // Stopped first (SIGTERM, 10 s: the processes write their status, the recorder closes its file), then
  // removed (a --rm container may be gone by then).
  return "ids=$(docker ps -aq --filter label=satsim.run=" + run_id + "); [ -z \"$ids\" ] || " +
         "{ docker stop -t 10 $ids; docker rm -f $ids 2> /dev/null; }; docker network rm " + network;
}

void Docker::CleanUp() {
  if (!on || cleaned) return;
  cleaned = true;
  RunToEnd("/bin/sh", {"-c", CleanUpCommand()}, dir + "/logs/docker-cleanup.log");
}

}  // namespace satsim::launcher
