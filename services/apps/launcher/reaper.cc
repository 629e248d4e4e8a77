#include "reaper.h"

#include <dirent.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "supervisor.h"

namespace satsim::launcher {

namespace {

std::string CommandLineOf(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/cmdline");
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  for (char& c : s) {
    if (c == '\0') c = ' ';
  }
  return s;
}

// Live (not zombie) processes whose command line holds `needle`, other than this one.
int CountProcessesWith(const std::string& needle) {
  int n = 0;
  DIR* d = opendir("/proc");
  if (!d) return 0;
  while (dirent* e = readdir(d)) {
    const pid_t pid = std::atoi(e->d_name);
    if (pid <= 0 || pid == getpid() || ProcessState(pid) == 'Z') continue;
    if (CommandLineOf(pid).find(needle) != std::string::npos) ++n;
  }
  closedir(d);
  return n;
}

void Log(std::FILE* log, const std::string& what) {
  if (!log) return;
  std::fprintf(log, "[satsim reap] %s\n", what.c_str());
  std::fflush(log);
}

}  // namespace

pid_t StartReaper(const ReaperTask& task) {
  const pid_t parent = getpid();
  const std::string exe = BinDir() + "/satsim";
  std::vector<std::string> args = {exe, "reap", "--parent", std::to_string(parent), "--dir", task.dir};
  if (!task.docker_cleanup.empty()) {
    args.push_back("--docker-cleanup");
    args.push_back(task.docker_cleanup);
  }
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    setpgid(0, 0);                       // not in the launcher's groups: its stop signals and Ctrl-C miss it
    prctl(PR_SET_PDEATHSIG, SIGUSR1);    // the launcher's death (kept across exec)
    if (getppid() != parent) kill(getpid(), SIGUSR1);   // it died before that line: clean up at once
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

void StopReaper(pid_t reaper) {
  if (reaper <= 0) return;
  kill(reaper, SIGTERM);
  int status = 0;
  waitpid(reaper, &status, 0);
}

int RunReaper(pid_t parent, const ReaperTask& task) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGUSR1);
  sigaddset(&set, SIGTERM);
  sigprocmask(SIG_BLOCK, &set, nullptr);   // taken by sigwait below, never by a handler
  std::signal(SIGINT, SIG_IGN);
  std::signal(SIGHUP, SIG_IGN);            // the launcher's terminal may go with it
  int sig = 0;
  if (getppid() != parent) {
    sig = SIGUSR1;   // (a SIGUSR1 raised before the mask is lost; the launcher is gone either way)
  } else if (sigwait(&set, &sig) != 0) {
    return 1;
  }
  if (sig == SIGTERM) return 0;   // the launcher ended normally and cleaned up itself
  std::FILE* log = std::fopen((task.dir + "/logs/reaper.log").c_str(), "a");
  Log(log, "the launcher (pid " + std::to_string(parent) + ") died: cleaning up its run " + task.dir);
  // Containers are the docker daemon's, not its children: stopped and removed first (their processes show
  // in /proc with `--out DIR` too).
  if (!task.docker_cleanup.empty()) {
    const int rc = RunToEnd("/bin/sh", {"-c", task.docker_cleanup}, task.dir + "/logs/docker-cleanup.log");
    Log(log, "containers and network removed (exit " + std::to_string(rc) + ", logs/docker-cleanup.log)");
  }
  // Its native processes die with it (SIGKILL); the recorder closes its file first (up to a minute).
  const auto deadline = Clock::now() + std::chrono::seconds(90);
  while (CountProcessesWith("--out " + task.dir) > 0 && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const int left = CountProcessesWith("--out " + task.dir);
  if (left > 0) Log(log, std::to_string(left) + " process(es) of the run still running after 90 s");
  const int rc = RunToEnd("/usr/bin/fastdds", {"shm", "clean"}, task.dir + "/logs/shm-clean-reaper.log");
  Log(log, "fastdds shm clean: exit " + std::to_string(rc));
  if (log) std::fclose(log);
  return 0;
}

}  // namespace satsim::launcher
