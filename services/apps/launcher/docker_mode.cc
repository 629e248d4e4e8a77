#include "docker_mode.h"

#include <unistd.h>

#include "supervisor.h"

extern char** environ;

namespace satsim::launcher {

std::vector<std::string> Docker::HolderArgs() const {
  // The run's network and IPC namespace: on the run's internal network (no route off the host), /dev/shm for
  // Fast DDS's shared-memory transport and data sharing. It only sleeps; every process joins it.
  return {"run", "-d", "--rm", "--init", "--name", Container("net"), "--hostname", "satsim", "--network", network,
          "--ipc", "shareable", "--shm-size", "1g", "--label", "satsim.run=" + run_id, "satsim:latest",
          "sleep", "infinity"};
}

std::vector<std::string> Docker::RunArgs(const std::string& process, const std::string& exe,
                                         const std::vector<std::string>& args) const {
  // Each process in its own container (file system, processes), all in the holder's network and IPC namespace,
  // like the containers of one pod: 127.0.0.1 and shared memory are the run's, as natively (docs/docker.md).
  const std::string holder = "container:" + Container("net");
  std::vector<std::string> a = {"run", "--rm", "--init", "--name", Container(process), "--network", holder, "--ipc",
                                holder, "--label", "satsim.run=" + run_id};
  for (const auto& m : mounts) {
    a.push_back("-v");
    a.push_back(m + ":" + m);
  }
  // The run's SATSIM_* settings (domain, recorders, log level, its identity) go in; the DDS profile is the
  // native one (loopback and shared memory), installed in the image.
  std::string identity;
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e;
    if (kv.rfind("SATSIM_", 0) == 0 && kv.rfind("SATSIM_DDS_", 0) != 0 && kv.rfind("SATSIM_DISCOVERY_SERVER", 0) != 0) {
      a.push_back("-e");
      a.push_back(kv);
      if (kv.rfind("SATSIM_IDENTITY=", 0) == 0) identity = kv.substr(std::string("SATSIM_IDENTITY=").size());
    }
  }
  // A secured run: the container gets its own identity folder only (its key, certificate, permissions and the
  // two CA certificates), read-only (docs/security.md). The security folder itself is covered by an empty tmpfs:
  // it may lie inside a mounted folder (the scenario's: `dds.security_dir: sec`), whose other identities and
  // CA keys the container must not see.
  if (!security_dir.empty()) {
    a.push_back("--mount");
    a.push_back("type=tmpfs,destination=" + security_dir);
  }
  if (!identity.empty()) {
    a.push_back("-v");
    a.push_back(identity + ":" + identity + ":ro");
  }
  a.push_back("-e");
  a.push_back("SATSIM_DDS_PROFILE=/opt/satsim/share/satsim/satsim_profiles.xml");
  a.push_back("-e");
  a.push_back("SATSIM_DDS_DATA_SHARING=auto");   // (the image's default, off, is for the compose path's UDP)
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
