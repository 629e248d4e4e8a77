// The reaper: a small process of its own that outlives a killed launcher and removes what the launcher
// would have removed at the end (docs/reliability.md). The launcher's children die with it (SIGKILL by
// PR_SET_PDEATHSIG; the recorder gets SIGTERM and closes its file), but containers belong to the docker
// daemon, not to the launcher, and shared-memory segments stay in /dev/shm after their owners die.
//
// `satsim run` starts it first (`satsim reap`, an internal command): it gets SIGUSR1 when the launcher dies
// (PR_SET_PDEATHSIG survives its exec), stops and removes the run's containers and network (--docker),
// waits for the run's processes (those with `--out DIR`) to be gone, and runs `fastdds shm clean` (which
// removes only segments whose owners are dead). A launcher that ends normally cleans up itself and stops the reaper with
// SIGTERM.
#pragma once

#include <sys/types.h>

#include <string>

namespace satsim::launcher {

struct ReaperTask {
  std::string dir;              // the run's folder: its processes have `--out DIR`; the log is DIR/logs/reaper.log
  std::string docker_cleanup;   // the shell command that removes the run's containers and network ("": native)
};

// Starts the reaper for this launcher; its pid (stop it with StopReaper once the launcher has cleaned up).
pid_t StartReaper(const ReaperTask& task);
void StopReaper(pid_t reaper);

// The reaper's own main (`satsim reap --parent PID --dir DIR [--docker-cleanup CMD]`): waits for SIGUSR1
// (the launcher died: clean up) or SIGTERM (it ended normally: nothing to do). Exit code.
int RunReaper(pid_t parent, const ReaperTask& task);

}  // namespace satsim::launcher
