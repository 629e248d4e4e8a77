// The launcher's supervision of its child processes: starting them (each in its own process group, its
// output piped to its log with the first error line kept), describing how they ended, stopping them.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace satsim::launcher {

using Clock = std::chrono::steady_clock;

struct Child {
  std::string process;
  std::string executable;
  std::vector<std::string> nodes;
  pid_t pid = -1;
  bool exited = false;
  int exit_code = -1;     // exit status, or 128 + signal
  std::string how;        // "exit 0", "signal 9 (Killed)"
  bool was_stopped = false;   // the recorder was stopped (SIGSTOP, state T) when StopRecorder came to it
};

// The process's state letter in /proc/PID/stat ('R', 'S', 'T' stopped, 'Z' zombie, ...; 0 if gone).
char ProcessState(pid_t pid);
// Whether the process is stopped (state T or t).
bool IsStopped(pid_t pid);

// The folder of the running executable (the build's or the installation's bin/).
std::string BinDir();

// Starts `exe` with `args` in its own process group, stdin /dev/null, stdout and stderr into `log_path`
// (through a pipe the launcher reads: FirstError keeps the first "[error] " line). The child dies with the
// launcher (PR_SET_PDEATHSIG).
pid_t Spawn(const std::string& exe, const std::vector<std::string>& args, const std::string& log_path);

// The first error line a child printed ("" if none); ErrorOf: the same as ": <text>", or "".
std::string FirstError(pid_t pid);
std::string ErrorOf(pid_t pid);

// "exit N" or "signal N (Name)"; *code = the exit status or 128 + the signal.
std::string Describe(int status, int* code);

// The run's progress line (DIR/progress, written by the clock) on stderr.
bool ReadProgress(const std::string& dir, int64_t& t_ns, int64_t& total_ns, uint64_t& step);
void ShowProgress(const std::string& dir, Clock::time_point start, bool final_line);

// Stops every child that has not exited: SIGCONT (a stopped process handles SIGTERM only once continued),
// SIGTERM to its process group, `wait_s` to exit (it writes its status and closes its files), then SIGKILL.
void StopAll(std::vector<Child>& children, double wait_s);

// The recorder stops after the run: SIGCONT, SIGTERM, and up to 90 s to commit what it still holds.
void StopRecorder(Child& rec);

// Runs a command to its end, output to `log`; its exit code (128 + signal if killed).
int RunToEnd(const std::string& exe, const std::vector<std::string>& args, const std::string& log);

}  // namespace satsim::launcher
