// satsim-safe-mode-study: paper 000's safe mode in one process, many runs (no DDS; the same nodes).
//   montecarlo   N runs over random initial attitudes, rates up to --max-rate-degps, dates through the
//                year (the orbit keeps its 22:30 ascending-node local time) and sensor seeds
//   sensitivity  the reference case with T_u, l^m and magnetometer noise varied one at a time
//   variants     the readings of the paper the docs compare (retargeting, gamma, GG feed-forward)
// Prints a table and writes OUT/study.csv; figures for docs/safe_mode.md.
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "study_common.h"
#include "satsim/nodes/registry.h"
#include "satsim/astro/ephemeris.h"
#include "satsim/astro/epoch.h"
#include "satsim/runtime/host.h"
#include "satsim/runtime/inprocess_bus.h"

using namespace satsim;
namespace fs = std::filesystem;

namespace {

struct RunResult {
  std::string label;
  nlohmann::json m;
  double wall_s = 0;
  bool ok = false;
  std::string error;
};

RunResult RunOne(const YAML::Node& root, const std::string& dir, const std::string& label) {
  RunResult r;
  r.label = label;
  const auto start = std::chrono::steady_clock::now();
  r.m = study::RunInProcess(root, dir, &r.ok, &r.error);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

// phi_sp over the last three orbits: mean of the orbit means, and the largest orbit maximum.
std::pair<double, double> FinalPhi(const nlohmann::json& m) {
  if (!m.contains("phi_sp_deg_orbit_mean")) return {NAN, NAN};
  const auto means = m["phi_sp_deg_orbit_mean"].get<std::vector<double>>();
  const auto maxes = m["phi_sp_deg_orbit_max"].get<std::vector<double>>();
  double mean = 0, mx = 0;
  int n = 0;
  for (size_t i = means.size() >= 3 ? means.size() - 3 : 0; i < means.size(); ++i, ++n) {
    mean += means[i];
    mx = std::max(mx, maxes[i]);
  }
  return {n ? mean / n : NAN, mx};
}

void PrintRow(std::FILE* csv, const RunResult& r, const std::string& extra) {
  const auto& m = r.m;
  const auto [final_mean, final_max] = FinalPhi(m);
  const double period = 5947.4;
  const double damping = m.value("damping_time_s", -1.0);
  std::printf("%-34s %s s1end=%2d damp=%7.0fs turn=%2d phi 8-15 mean=%5.1f max=%5.1f; last 3 mean=%5.1f max=%5.1f "
              "impulse=%8.0f viol=%d %s\n",
              r.label.c_str(), r.ok ? "ok " : "ERR", m.value("stage1_end_orbit", -1), damping,
              m.value("panel_turn_orbit", -1), m.value("phi_sp_deg_steady_mean", -1.0),
              m.value("phi_sp_deg_steady_max", -1.0), final_mean, final_max, m.value("mtb_dipole_impulse_Am2s", -1.0),
              m.value("sunlit_only_violations", -1), r.ok ? "" : r.error.c_str());
  std::fprintf(csv, "%s,%d,%d,%.1f,%.2f,%d,%.3f,%.3f,%.3f,%.3f,%.1f,%d,%s\n", r.label.c_str(), r.ok ? 1 : 0,
               m.value("stage1_end_orbit", -1), damping, damping >= 0 ? damping / period : -1.0,
               m.value("panel_turn_orbit", -1), m.value("phi_sp_deg_steady_mean", -1.0),
               m.value("phi_sp_deg_steady_max", -1.0), final_mean, final_max, m.value("mtb_dipole_impulse_Am2s", -1.0),
               m.value("sunlit_only_violations", -1), extra.c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"paper 000 safe mode: Monte Carlo, sensitivity and variants, in-process"};
  std::string mode = "montecarlo", base_path = "scenarios/safe_mode_sso.yaml", out = "out/safe_mode_study";
  int runs = 100;
  uint64_t seed = 2026;
  double max_rate_degps = 2.0;
  int orbits = 15;
  app.add_option("mode", mode, "montecarlo | sensitivity | variants")->check(CLI::IsMember({"montecarlo", "sensitivity", "variants"}));
  app.add_option("--scenario", base_path, "the reference scenario");
  app.add_option("--out", out, "output folder");
  app.add_option("--runs", runs, "Monte Carlo runs");
  app.add_option("--seed", seed, "Monte Carlo seed");
  app.add_option("--max-rate-degps", max_rate_degps, "largest initial rate");
  app.add_option("--orbits", orbits, "orbits per run (nodal period 5,947.4 s)");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::warn);
  const YAML::Node base = YAML::LoadFile(base_path);
  fs::create_directories(out);
  std::FILE* csv = std::fopen((out + "/study.csv").c_str(), "w");
  std::fprintf(csv, "label,ok,stage1_end_orbit,damping_time_s,damping_orbits,panel_turn_orbit,phi_steady_mean_deg,"
                    "phi_steady_max_deg,phi_last3_mean_deg,phi_last3_max_deg,mtb_impulse_Am2s,sunlit_violations,parameters\n");
  auto fresh = [&]() {
    YAML::Node r = YAML::Clone(base);
    r["scenario"].remove("plots");
    r["scenario"]["duration_s"] = orbits * 5947.4 - 11.0;
    study::NodeNamed(r, "plant")["write_truth_csv"] = false;
    return r;
  };
  std::vector<RunResult> results;

  if (mode == "montecarlo") {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0, 1);
    std::normal_distribution<double> n01;
    for (int i = 0; i < runs; ++i) {
      YAML::Node r = fresh();
      const int day = static_cast<int>(u01(rng) * 365);
      const astro::Epoch e0 = astro::Epoch::FromIsoUtc("2026-01-01T12:00:00Z");
      const astro::Epoch epoch = astro::Epoch::FromJulianDateUtc(2451545.0 + e0.DaysSinceJ2000Utc() + day);
      const std::string iso = epoch.ToIsoUtc();
      const Eigen::Vector3d s = astro::SunPositionN(epoch, 0);
      const double raan = std::fmod(std::atan2(s.y(), s.x()) * 180 / M_PI + 157.5 + 720.0, 360.0);
      Eigen::Quaterniond q(n01(rng), n01(rng), n01(rng), n01(rng));
      q.normalize();
      Eigen::Vector3d axis(n01(rng), n01(rng), n01(rng));
      axis.normalize();
      const double rate = max_rate_degps * u01(rng);
      const Eigen::Vector3d w = axis * rate;
      r["scenario"]["epoch_utc"] = iso;
      YAML::Node plant = study::NodeNamed(r, "plant");
      plant["orbit"]["raan_deg"] = raan;
      YAML::Node att = plant["attitude"];
      att.remove("q_SB");
      att["q_NB"] = std::vector<double>{q.w(), q.x(), q.y(), q.z()};
      att["w_NB_B_degps"] = std::vector<double>{w.x(), w.y(), w.z()};
      study::NodeNamed(r, "gnss")["seed"] = static_cast<int64_t>(rng() >> 2);
      study::NodeNamed(r, "magnetometer")["seed"] = static_cast<int64_t>(rng() >> 2);
      char label[64];
      std::snprintf(label, sizeof label, "mc%03d", i);
      char params[256];
      std::snprintf(params, sizeof params, "epoch=%s rate_degps=%.3f q=[%.4f %.4f %.4f %.4f]", iso.c_str(), rate, q.w(), q.x(),
                    q.y(), q.z());
      results.push_back(RunOne(r, out + "/" + label, label));
      PrintRow(csv, results.back(), params);
    }
    std::vector<double> s1, damp, phim, phix;
    std::map<int, int> hist, after_damping;
    int failed = 0;
    for (const auto& r : results) {
      const int e = r.m.value("stage1_end_orbit", -1);
      ++hist[e];
      if (e > 0) s1.push_back(e);
      damp.push_back(r.m.value("damping_time_s", -1.0));
      const auto [fm, fx] = FinalPhi(r.m);
      phim.push_back(fm);
      phix.push_back(fx);
      const double period = 5947.4, d = r.m.value("damping_time_s", -1.0);
      if (e > 0 && d >= 0) ++after_damping[e - (static_cast<int>(d / period) + 1)];
      if (!r.ok || e < 0 || r.m.value("sunlit_only_violations", 1) != 0) ++failed;
    }
    std::printf("\nstage1_end_orbit histogram (-1: not reached):");
    for (auto [k, v] : hist) std::printf("  %d: %d", k, v);
    std::printf("\norbits from the one where damping ended to the end of stage 1:");
    for (auto [k, v] : after_damping) std::printf("  %d: %d", k, v);
    std::printf("\ndamping time [s]: median %.0f, 90%% %.0f, max %.0f\n", study::Percentile(damp, 0.5), study::Percentile(damp, 0.9),
                study::Percentile(damp, 1.0));
    std::printf("phi_sp over the last 3 orbits [deg]: orbit mean median %.1f, 90%% %.1f, max %.1f; largest value median %.1f, 90%% %.1f, max %.1f\n",
                study::Percentile(phim, 0.5), study::Percentile(phim, 0.9), study::Percentile(phim, 1.0), study::Percentile(phix, 0.5),
                study::Percentile(phix, 0.9), study::Percentile(phix, 1.0));
    std::printf("runs failing (error, stage 1 not over in %d orbits, or MTB on in eclipse): %d of %zu\n", orbits, failed,
                results.size());
  } else {
    struct Case {
      std::string label;
      std::function<void(YAML::Node&)> edit;
    };
    std::vector<Case> cases;
    if (mode == "sensitivity") {
      for (double tu : {8.0, 16.0, 32.0}) {
        cases.push_back({"T_u=" + std::to_string(static_cast<int>(tu)) + "s", [tu](YAML::Node& r) { study::NodeNamed(r, "fsw")["T_u_s"] = tu; }});
      }
      for (double lm : {25.0, 100.0}) {
        cases.push_back({"l_m=" + std::to_string(static_cast<int>(lm)) + "Am2", [lm](YAML::Node& r) {
                           study::NodeNamed(r, "fsw")["l_max_Am2"] = lm;
                           study::NodeNamed(r, "mtb")["max_dipole_Am2"] = lm;
                         }});
      }
      for (double nz : {0.0, 500.0, 2000.0}) {
        cases.push_back({"mag_noise=" + std::to_string(static_cast<int>(nz)) + "nT",
                         [nz](YAML::Node& r) { study::NodeNamed(r, "magnetometer")["noise_sigma_nT"] = nz; }});
      }
    } else {
      auto v = [](std::string rt, std::string pr, bool ff) {
        return [rt, pr, ff](YAML::Node& r) {
          YAML::Node f = study::NodeNamed(r, "fsw");
          f["retarget"] = rt;
          f["panel_reference"] = pr;
          f["gravity_gradient_feedforward"] = ff;
        };
      };
      cases = {{"literal: mean_b2 / mean_b2", v("mean_b2", "mean_b2", false)},
               {"mean_b2 target / mean_sun gamma", v("mean_b2", "mean_sun", false)},
               {"sun target / mean_b2 gamma", v("sun", "mean_b2", false)},
               {"reference: sun / mean_sun", v("sun", "mean_sun", false)},
               {"offset-compensated / mean_sun", v("offset_compensated", "mean_sun", false)},
               {"sun / mean_sun + GG feed-forward", v("sun", "mean_sun", true)},
               {"literal + GG feed-forward", v("mean_b2", "mean_b2", true)}};
    }
    int i = 0;
    for (const auto& c : cases) {
      YAML::Node r = fresh();
      c.edit(r);
      results.push_back(RunOne(r, out + "/case" + std::to_string(i++), c.label));
      PrintRow(csv, results.back(), "");
    }
  }
  std::fclose(csv);
  std::printf("table: %s/study.csv\n", out.c_str());
  return 0;
}
