#include "supervisor.h"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace satsim::launcher {

namespace fs = std::filesystem;

namespace {

// A child's output: through a pipe into its log file, by a thread of the launcher that also keeps the
// first error line (the cause; what follows is mostly its consequences). The log may live on the disk that filled up, and the status file that would have said
// why may be missing: the verdict then still has the process's own words (docs/reliability.md).
class ChildOutput {
 public:
  ChildOutput(int read_fd, const std::string& log_path) : fd_(read_fd) {
    log_ = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  }
  ~ChildOutput() {
    close(fd_);
    if (log_ >= 0) close(log_);
  }
  void Pump() {
    char buf[4096];
    std::string line;
    while (true) {
      const ssize_t n = read(fd_, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      if (log_ >= 0 && write(log_, buf, static_cast<size_t>(n)) != n) {
        // (A full disk: the log is cut here; the error lines are still kept below.)
      }
      for (ssize_t i = 0; i < n; ++i) {
        if (buf[i] != '\n') {
          if (line.size() < 2000) line += buf[i];
          continue;
        }
        const auto at = line.find("[error] ");
        if (at != std::string::npos) {
          std::lock_guard<std::mutex> lock(mutex_);
          if (first_error_.empty()) first_error_ = line.substr(at + 8);
        }
        line.clear();
      }
    }
  }
  std::string first_error() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return first_error_;
  }

 private:
  int fd_;
  int log_ = -1;
  mutable std::mutex mutex_;
  std::string first_error_;
};

std::mutex g_outputs_mutex;
std::map<pid_t, std::shared_ptr<ChildOutput>> g_outputs;

}  // namespace

std::string BinDir() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : self.parent_path().string();
}

std::string FirstError(pid_t pid) {
  std::lock_guard<std::mutex> lock(g_outputs_mutex);
  auto it = g_outputs.find(pid);
  return it == g_outputs.end() ? "" : it->second->first_error();
}

std::string ErrorOf(pid_t pid) {
  const std::string e = FirstError(pid);
  return e.empty() ? "" : ": " + e;
}

pid_t Spawn(const std::string& exe, const std::vector<std::string>& args, const std::string& log_path) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe failed: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    setpgid(0, 0);   // its own process group: the launcher stops it with everything it started
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    std::fprintf(stderr, "cannot execute %s\n", exe.c_str());
    _exit(127);
  }
  setpgid(pid, pid);   // (also here: the child may not have run yet when the launcher signals its group)
  close(fds[1]);
  auto out = std::make_shared<ChildOutput>(fds[0], log_path);
  {
    std::lock_guard<std::mutex> lock(g_outputs_mutex);
    g_outputs[pid] = out;
  }
  std::thread([out] { out->Pump(); }).detach();
  return pid;
}

std::string Describe(int status, int* code) {
  if (WIFEXITED(status)) {
    *code = WEXITSTATUS(status);
    return "exit " + std::to_string(*code);
  }
  if (WIFSIGNALED(status)) {
    *code = 128 + WTERMSIG(status);
    std::string how = "signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
    // (What a DDS process dies of when /dev/shm is full: Fast DDS's shared memory is mapped, then written.)
    if (WTERMSIG(status) == SIGBUS) how += ": /dev/shm full? (Fast DDS's shared memory is there)";
    return how;
  }
  *code = -1;
  return "unknown";
}

bool ReadProgress(const std::string& dir, int64_t& t_ns, int64_t& total_ns, uint64_t& step) {
  std::ifstream f(dir + "/progress");
  return static_cast<bool>(f >> t_ns >> total_ns >> step);
}

void ShowProgress(const std::string& dir, Clock::time_point start, bool final_line) {
  int64_t t = 0, total = 1;
  uint64_t step = 0;
  if (!ReadProgress(dir, t, total, step)) return;
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  const bool tty = isatty(STDERR_FILENO);
  std::fprintf(stderr, "%s[satsim] t = %.1f / %.1f s (%5.1f %%), step %llu, %.0fx real time%s", tty ? "\r" : "",
               t * 1e-9, total * 1e-9, 100.0 * t / std::max<int64_t>(total, 1), static_cast<unsigned long long>(step),
               wall > 0 ? t * 1e-9 / wall : 0.0, (tty && !final_line) ? "" : "\n");
  std::fflush(stderr);
}

char ProcessState(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  std::getline(f, line);
  const auto rp = line.rfind(')');   // (the command name may hold anything, ')' too)
  return rp != std::string::npos && rp + 2 < line.size() ? line[rp + 2] : 0;
}

bool IsStopped(pid_t pid) {
  const char state = ProcessState(pid);
  return state == 'T' || state == 't';
}

void StopAll(std::vector<Child>& children, double wait_s) {
  for (auto& c : children) {
    if (!c.exited && c.pid > 0) {
      kill(-c.pid, SIGCONT);   // a stopped (hung) process handles SIGTERM only once continued
      kill(-c.pid, SIGTERM);   // (its process group: what it started goes too)
    }
  }
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait_s));
  for (auto& c : children) {
    while (!c.exited && Clock::now() < deadline) {
      int status = 0;
      if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
        c.exited = true;
        c.how = Describe(status, &c.exit_code) + " (stopped by the launcher)";
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
  }
  for (auto& c : children) {
    if (!c.exited) {
      kill(-c.pid, SIGKILL);
      int status = 0;
      waitpid(c.pid, &status, 0);
      c.exited = true;
      c.how = Describe(status, &c.exit_code) + " (killed by the launcher)";
    }
  }
}

// The recorder stops after the run: SIGTERM, and time to commit what it still holds.
void StopRecorder(Child& rec) {
  if (rec.pid <= 0 || rec.exited) return;
  rec.was_stopped = IsStopped(rec.pid);
  kill(rec.pid, SIGCONT);   // a stopped recorder handles nothing until continued
  kill(rec.pid, SIGTERM);
  const auto deadline = Clock::now() + std::chrono::seconds(90);   // it may have a backlog to store (≤ 60 s)
  int status = 0;
  while (Clock::now() < deadline) {
    if (waitpid(rec.pid, &status, WNOHANG) == rec.pid) {
      rec.exited = true;
      rec.how = Describe(status, &rec.exit_code);
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(rec.pid, SIGKILL);
  waitpid(rec.pid, &status, 0);
  rec.exited = true;
  rec.how = Describe(status, &rec.exit_code) + " (killed by the launcher)";
}

// Runs a command to its end, output to `log`; its exit code.
int RunToEnd(const std::string& exe, const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = Spawn(exe, args, log);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

}  // namespace satsim::launcher
