// satsim-ground: the ground station.
//   satsim-ground allowed SCENARIO [--years 7] [--out DIR] [--apogee-window-deg 20] [--perigee-window-deg 10]
//                 [--psi-deg 30] [--delta-deg 0]
//       paper 002's allowed-orbit series (figure 6) for the scenario's plant orbit and epoch:
//       DIR/allowed_orbits.csv, DIR/plots/fig6_allowed_orbits.png, and the allowed fraction.
//   satsim-ground --scenario FILE --process NAME [--out DIR]
//       hosts the scenario's ground-station nodes over DDS (as every satsim-<kind> executable).
#include <CLI/CLI.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>

#include "../../services/nodes/src/plant_node.h"
#include "satsim/ground/allowed_orbits.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/scenario.h"

int NodeProcessMain(int argc, char** argv);

using namespace satsim;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = M_PI / 180;

int Allowed(const std::string& scenario_path, const std::string& out, const ground::AllowedSeriesOptions& opt) {
  const runtime::Scenario sc = runtime::LoadScenario(scenario_path);
  const runtime::NodeSpec& plant_spec = sc.ClockNode();
  if (plant_spec.kind != "plant") throw std::runtime_error(sc.file + ": the scenario has no plant (its orbit is needed)");
  const runtime::ConfigReader plant = nodes::NodeConfig(plant_spec, sc);
  const plant::OrbitalElements el = nodes::ReadOrbitElements(plant.Child("orbit"));
  std::printf("%s: allowed-orbit series over %.1f years from %s (a %.0f km, e %.4f, i %.2f deg)\n", sc.name.c_str(),
              opt.years, sc.epoch_utc.c_str(), el.semi_major_axis * 1e-3, el.eccentricity, el.inclination / kDeg);
  const auto series = ground::AllowedOrbitSeries(plant::Epoch::FromIsoUtc(sc.epoch_utc), el, opt, [](double f) {
    std::printf("  %3.0f %%\r", f * 100);
    std::fflush(stdout);
  });
  fs::create_directories(out + "/plots");
  const std::string csv = out + "/allowed_orbits.csv";
  ground::WriteAllowedSeriesCsv(series, csv);
  std::printf("  %zu orbits: allowed at the apogee %.1f %%, at the perigee %.1f %%, both %.1f %% -> %s\n",
              series.orbits.size(), series.apogee_fraction * 100, series.perigee_fraction * 100,
              series.allowed_fraction * 100, csv.c_str());
  double hp_min = 1e30, hp_max = -1e30, dev_max = 0;
  for (const auto& o : series.orbits) {
    hp_min = std::min(hp_min, o.perigee_height_km);
    hp_max = std::max(hp_max, o.perigee_height_km);
    dev_max = std::max(dev_max, std::abs(o.raan_drift_deviation_deg));
  }
  std::printf("  without corrections: perigee height %.1f .. %.1f km (from %.1f), RAAN-drift deviation up to %.3f deg "
              "(nominal drift %.5f deg/day)\n",
              hp_min, hp_max, series.orbits.front().perigee_height_km, dev_max, series.nominal_raan_rate_degpd);
  const std::string gp = std::string(SATSIM_GROUND_PLOTS) + "/allowed_orbits.gp";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string dir = "dir='" + fs::absolute(out).string() + "'";
    execl("/usr/bin/gnuplot", "gnuplot", "-e", dir.c_str(), gp.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    std::printf("  figures: %s/plots/fig6_allowed_orbits.png, fig7_uncontrolled_hp_raan.png\n", out.c_str());
  } else {
    std::printf("  figure: gnuplot failed (%s)\n", gp.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "allowed") != 0) return NodeProcessMain(argc, argv);
  CLI::App app{"satsim-ground: paper 002's ground-station planner"};
  std::string scenario, out = "out/allowed_orbits";
  ground::AllowedSeriesOptions opt;
  double apo = 20, peri = 10, psi = 30, delta = 0;
  auto* allowed = app.add_subcommand("allowed", "the allowed-orbit series (paper 002, figure 6)");
  allowed->add_option("scenario", scenario, "scenario YAML (its plant's orbit and the epoch)")->required();
  allowed->add_option("--years", opt.years, "length of the series")->check(CLI::Range(0.01, 30.0));
  allowed->add_option("--out", out, "output folder");
  allowed->add_option("--apogee-window-deg", apo, "half width of the apogee window [deg of true anomaly]")
      ->check(CLI::Range(0.0, 90.0));
  allowed->add_option("--perigee-window-deg", peri, "half width of the perigee window [deg]")->check(CLI::Range(0.0, 90.0));
  allowed->add_option("--psi-deg", psi, "limit angle between the Sun and the body X-Y plane [deg]")->check(CLI::Range(0.0, 90.0));
  allowed->add_option("--delta-deg", delta, "margin of the Sun-Y limit: angle <= 90 - delta [deg]")->check(CLI::Range(0.0, 90.0));
  CLI11_PARSE(app, argc, argv);
  opt.windows = {apo * kDeg, peri * kDeg};
  opt.limits = {delta * kDeg, psi * kDeg};
  try {
    return Allowed(scenario, out, opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim-ground: %s\n", e.what());
    return 2;
  }
}
