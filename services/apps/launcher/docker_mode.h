// `satsim run --docker`: every process in its own container of satsim:latest, all of them in the network and
// IPC namespace of one holder container on an internal bridge network of this run (no route off the host):
// 127.0.0.1 and shared memory are the run's own, and discovery is the scenario's, as natively.
// Each container is started attached by `docker run` as a child of the launcher, so the native
// supervision (exit codes, status files, the clock's verdict) is the same; paths are mounted at the same
// absolute paths, so the scenario, its files and DIR read the same inside. docs/docker.md.
#pragma once

#include <string>
#include <vector>

namespace satsim::launcher {

struct Docker {
  bool on = false;
  std::string run_id;    // satsim-<run id>: container-name prefix, network name and label value
  std::string network;
  std::vector<std::string> mounts;   // absolute host folders mounted at the same path
  std::string dir;                   // the run's folder (logs)
  std::string security_dir;          // a secured run's identities folder (absolute), hidden but for each one's own
  bool cleaned = false;
  ~Docker() { CleanUp(); }

  std::string Container(const std::string& process) const { return run_id + "-" + process; }

  // The `docker run -d` arguments of the holder of the run's network and IPC namespace (Container("net")).
  std::vector<std::string> HolderArgs() const;

  // The `docker run` argument list for one process (exe: the executable's name inside the image).
  std::vector<std::string> RunArgs(const std::string& process, const std::string& exe,
                                   const std::vector<std::string>& args) const;

  // The shell command that removes every container of the run (whatever state it is in) and its network.
  std::string CleanUpCommand() const;

  // Runs CleanUpCommand once (logs/docker-cleanup.log).
  void CleanUp();
};

}  // namespace satsim::launcher
