#include "harness.h"

#include <dirent.h>
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace satsim::test {

namespace fs = std::filesystem;

std::string SourceDir() {
  const char* s = std::getenv("SATSIM_SOURCE_DIR");
  return s ? s : SATSIM_SOURCE_DIR_DEFAULT;
}

std::string BinDir() {
  const char* s = std::getenv("SATSIM_BIN_DIR");
  return s ? s : SATSIM_BIN_DIR_DEFAULT;
}

std::string TestDir(const std::string& name) {
  const std::string d = fs::temp_directory_path().string() + "/satsim-it-" + std::to_string(getpid()) + "-" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string ScenarioVariant(const std::string& repo_scenario, const std::string& out_path,
                            const std::function<void(YAML::Node&)>& edit) {
  YAML::Node root = YAML::LoadFile(SourceDir() + "/" + repo_scenario);
  edit(root);
  YAML::Emitter e;
  e << root;
  std::ofstream(out_path) << e.c_str() << "\n";
  return out_path;
}

YAML::Node NodeNamed(YAML::Node& root, const std::string& name) {
  for (auto n : root["nodes"]) {
    if (n["name"].as<std::string>() == name) return n;
  }
  throw std::runtime_error("no node " + name);
}

Launcher::Launcher(const std::vector<std::string>& args, int domain, const std::string& log_path,
                   const std::string& exe_name)
    : log_path_(log_path) {
  // The scenarios' own domains (scenarios/*.yaml) and the benchmarks' defaults (bench/*.sh) are left to
  // users: a test's run never shares a domain with a user's run or benchmark on the same machine.
  for (int reserved : {42, 47, 49, 50, 51, 55, 57, 58, 59}) {
    if (domain == reserved) {
      throw std::invalid_argument("test run on DDS domain " + std::to_string(domain) +
                                  ", a scenario's or benchmark's default: take another (tests/integration/harness.h)");
    }
  }
  start_ = Now();
  pid_ = fork();
  if (pid_ == 0) {
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    setenv("SATSIM_DOMAIN_ID", std::to_string(domain).c_str(), 1);
    const std::string exe = BinDir() + "/" + exe_name;
    std::vector<char*> argv{const_cast<char*>(exe.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
}

Launcher::~Launcher() {
  if (!waited_ && pid_ > 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
}

bool Launcher::running() {
  if (waited_) return false;
  int st = 0;
  const pid_t r = waitpid(pid_, &st, WNOHANG);
  if (r == pid_) {
    waited_ = true;
    result_.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    result_.wall_s = Now() - start_;
    result_.output = ReadFile(log_path_);
    return false;
  }
  return true;
}

Result Launcher::Wait(double timeout_s) {
  const double deadline = Now() + timeout_s;
  while (running()) {
    if (Now() > deadline) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      waited_ = true;
      result_.exit_code = -2;
      result_.output = ReadFile(log_path_) + "\n[test] launcher killed after the timeout";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return result_;
}

Result RunSatsim(const std::vector<std::string>& args, int domain, const std::string& log_path) {
  Launcher l(args, domain, log_path);
  return l.Wait();
}

std::string CommandLine(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/cmdline");
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  for (char& c : s) {
    if (c == '\0') c = ' ';
  }
  return s;
}

std::vector<pid_t> ProcessesWith(const std::string& needle) {
  std::vector<pid_t> out;
  DIR* d = opendir("/proc");
  while (dirent* e = readdir(d)) {
    const pid_t pid = std::atoi(e->d_name);
    if (pid <= 0 || pid == getpid()) continue;
    // Zombies (exited, not yet reaped by a parent) are not running processes.
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string line;
    std::getline(stat, line);
    const auto rp = line.rfind(')');
    if (rp != std::string::npos && rp + 2 < line.size() && line[rp + 2] == 'Z') continue;
    if (CommandLine(pid).find(needle) != std::string::npos) out.push_back(pid);
  }
  closedir(d);
  return out;
}

bool WaitForStep(const std::string& dir, uint64_t step, double timeout_s) {
  const double deadline = Now() + timeout_s;
  while (Now() < deadline) {
    std::ifstream f(dir + "/progress");
    int64_t t = 0, total = 0;
    uint64_t k = 0;
    if (f >> t >> total >> k && k >= step) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream f(path);
  if (!f) return nullptr;
  return nlohmann::json::parse(f, nullptr, false);
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void ExpectCompleted(const Result& r, const std::string& dir) {
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = ReadJson(dir + "/summary.json");
  ASSERT_TRUE(s.is_object()) << r.output;
  EXPECT_EQ(s["result"], "completed");
  for (auto& [name, n] : s["nodes"].items()) EXPECT_EQ(n["status"], "completed") << name;
}

std::string ClosedLoopCut(const std::string& out_path, double duration_s, const std::function<void(YAML::Node&)>& modify) {
  return ScenarioVariant("scenarios/safe_mode_sso.yaml", out_path, [&](YAML::Node& r) {
    r["scenario"]["duration_s"] = duration_s;
    r["scenario"].remove("plots");
    if (modify) modify(r);
  });
}

Background::Background(const std::string& cmd, const std::string& log) : rc_path_(log + ".rc") {
  std::remove(rc_path_.c_str());
  if (std::system(("( " + cmd + " > " + log + " 2>&1; echo $? > " + rc_path_ + " ) &").c_str()) != 0) {
    throw std::runtime_error("cannot start in the background: " + cmd);
  }
}

int Background::Wait(double timeout_s) {
  const double end = Now() + timeout_s;
  while (Now() < end) {
    std::ifstream in(rc_path_);
    int rc = -1;
    if (in >> rc) return rc;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return -1;
}

void ExpectSameFleet(const std::string& dir_a, const std::string& dir_b, const std::vector<std::string>& spacecraft,
                     const std::string& what) {
  const auto a = ReadJson(dir_a + "/summary.json"), b = ReadJson(dir_b + "/summary.json");
  for (const auto& sat : spacecraft) {
    const std::string truth = ReadFile(dir_a + "/" + sat + "/truth.csv");
    EXPECT_GT(truth.size(), 100u * 100u) << sat;
    EXPECT_TRUE(ReadFile(dir_b + "/" + sat + "/truth.csv") == truth) << sat << "'s truth differs " << what;
    EXPECT_EQ(a["metrics_by_spacecraft"][sat], b["metrics_by_spacecraft"][sat]) << sat << " " << what;
  }
  EXPECT_EQ(a["metrics"], b["metrics"]) << what;
}

}  // namespace satsim::test
