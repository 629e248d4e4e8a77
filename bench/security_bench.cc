// The cost of DDS Security (docs/security.md): each scenario run distributed unsecured and secured,
// alternating, in one run of this program; prints the medians of the step loop's rate, their ratio, and
// the start-up and shut-down time (wall minus loop) that authentication adds.
//
//   satsim-bench-security [--scenario scenarios/tumble.yaml --scenario scenarios/safe_mode_sso.yaml] [--rounds 3]
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string SelfDir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  buf[n > 0 ? n : 0] = 0;
  return fs::path(buf).parent_path().string();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

struct Figures {
  double loop_steps_per_s = 0, outside_loop_s = 0;
};

// One run; false (and the log named) if it did not complete.
bool Run(const std::string& bin, const std::string& scenario, const std::string& out, const std::string& security,
         int domain, Figures* f) {
  const std::string cmd = "SATSIM_DOMAIN_ID=" + std::to_string(domain) + " " + bin + "/satsim run " + scenario + " --out " +
                          out + " --no-plots" + (security.empty() ? "" : " --security " + security) + " > " + out +
                          ".txt 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "run failed: see %s.txt\n", out.c_str());
    return false;
  }
  const auto s = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
  if (s.value("result", "") != "completed") return false;
  f->loop_steps_per_s = s["loop_steps_per_second"];
  f->outside_loop_s = s["wall_s"].get<double>() - s["loop_wall_s"].get<double>();
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"satsim security benchmark: secured against unsecured runs"};
  std::vector<std::string> scenarios = {"scenarios/tumble.yaml", "scenarios/safe_mode_sso.yaml"};
  int rounds = 3;
  app.add_option("--scenario", scenarios, "scenarios to run (repeatable)");
  app.add_option("--rounds", rounds, "alternating rounds (medians reported)")->check(CLI::Range(1, 50));
  CLI11_PARSE(app, argc, argv);
  const char* env_domain = std::getenv("SATSIM_DOMAIN_ID");
  const int domain = env_domain ? std::atoi(env_domain) : 28;
  const std::string tmp = fs::temp_directory_path() / ("satsim-bench-security-" + std::to_string(getpid()));
  fs::create_directories(tmp);
  const std::string bin = SelfDir();
  std::string init = bin + "/satsim security init " + tmp + "/sec";
  for (const auto& s : scenarios) init += " --scenario " + s;
  if (std::system((init + " > " + tmp + "/init.txt 2>&1").c_str()) != 0) {
    std::fprintf(stderr, "security init failed: see %s/init.txt\n", tmp.c_str());
    return 1;
  }
  for (const auto& scenario : scenarios) {
    std::vector<double> plain_rate, secured_rate, plain_out, secured_out;
    for (int round = 0; round < rounds; ++round) {
      Figures p, s;
      if (!Run(bin, scenario, tmp + "/plain", "", domain, &p) || !Run(bin, scenario, tmp + "/secured", tmp + "/sec", domain, &s)) {
        return 1;
      }
      plain_rate.push_back(p.loop_steps_per_s);
      secured_rate.push_back(s.loop_steps_per_s);
      plain_out.push_back(p.outside_loop_s);
      secured_out.push_back(s.outside_loop_s);
      std::printf("%s round %d: unsecured %.0f steps/s (%.2f s outside the loop), secured %.0f steps/s (%.2f s)\n",
                  scenario.c_str(), round + 1, p.loop_steps_per_s, p.outside_loop_s, s.loop_steps_per_s, s.outside_loop_s);
      std::fflush(stdout);
    }
    const double ratio = Median(secured_rate) / Median(plain_rate);
    std::printf("%s: median unsecured %.0f steps/s, secured %.0f steps/s: ratio %.2f; start-up and shut-down "
                "%.2f s unsecured, %.2f s secured (+%.2f s)\n",
                scenario.c_str(), Median(plain_rate), Median(secured_rate), ratio, Median(plain_out),
                Median(secured_out), Median(secured_out) - Median(plain_out));
    std::fflush(stdout);
  }
  fs::remove_all(tmp);
  return 0;
}
