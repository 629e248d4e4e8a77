// satsim-cmg-study: paper 001's CMG slews in one process, many runs (the same nodes as the scenario).
//   agility     60 and 90 deg slews about random axes (SPOT-7: >= 2 deg/s, 1.7 arcmin after settling)
//   montecarlo  N random slews: random axes, angles up to 120 deg, random initial gimbal angles
//   baselines   the Monte Carlo slews with the null-motion law, the Moore-Penrose pseudo-inverse and
//               the singularity-robust inverse
// Prints a table and writes OUT/study.csv.
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "satsim/fsw/cmg_steering.h"
#include "study_common.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/host.h"
#include "satsim/runtime/inprocess_bus.h"

using namespace satsim;
namespace fs = std::filesystem;

namespace {

struct Slew {
  Eigen::Vector3d axis;
  double angle_deg;
  std::vector<double> gimbals_deg;
};

struct Stats {
  int runs = 0, success = 0;
  std::vector<double> min_psi, settle, slew, peak_gimbal, peak_body, final_err, final_psi;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"paper 001 CMG slews: agility, Monte Carlo, baselines, in-process"};
  std::string mode = "montecarlo", base_path = "scenarios/cmg_roll30.yaml", out = "out/cmg_study";
  int runs = 200;
  uint64_t seed = 2026;
  double max_rate = 5.0, max_accel = 2.0, pointing_arcmin = 1.7;
  std::string gimbals = "zero_momentum";
  app.add_option("mode", mode, "agility | montecarlo | baselines")->check(CLI::IsMember({"agility", "montecarlo", "baselines"}));
  app.add_option("--scenario", base_path, "the reference scenario");
  app.add_option("--out", out, "output folder");
  app.add_option("--runs", runs, "Monte Carlo slews");
  app.add_option("--seed", seed, "random seed");
  app.add_option("--max-slew-rate-degps", max_rate, "guidance rate limit");
  app.add_option("--max-slew-accel-degps2", max_accel, "guidance acceleration limit");
  app.add_option("--pointing-arcmin", pointing_arcmin, "success: error after settling");
  app.add_option("--gimbals", gimbals, "initial gimbal angles: zero_momentum (random Delta with H = 0) | uniform")
      ->check(CLI::IsMember({"zero_momentum", "uniform"}));
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::warn);
  const YAML::Node base = YAML::LoadFile(base_path);
  fs::create_directories(out);
  std::FILE* csv = std::fopen((out + "/study.csv").c_str(), "w");
  std::fprintf(csv, "label,law,angle_deg,axis_x,axis_y,axis_z,ok,success,final_error_arcmin,slew_time_s,slew_duration_s,"
                    "min_psi,max_gimbal_rate_degps,max_body_rate_degps\n");

  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  std::uniform_real_distribution<double> u01(0, 1);
  std::vector<Slew> slews;
  if (mode == "agility") {
    for (double angle : {60.0, 90.0}) {
      for (int i = 0; i < 10; ++i) {
        Eigen::Vector3d a(n01(rng), n01(rng), n01(rng));
        slews.push_back({a.normalized(), angle, {-60, 60, 60, -60}});
      }
    }
  } else {
    for (int i = 0; i < runs; ++i) {
      Eigen::Vector3d a(n01(rng), n01(rng), n01(rng));
      std::vector<double> g;
      if (gimbals == "uniform") {
        for (int k = 0; k < 4; ++k) g.push_back(-180 + 360 * u01(rng));
      } else {
        // A random split Delta of zero momentum (the FSW's usual state between slews), either sign.
        const fsw::DeltaRange dr = fsw::FeasibleDelta(Eigen::Vector3d::Zero());
        const double D = dr.a + (dr.b - dr.a) * (0.02 + 0.96 * u01(rng));
        const fsw::Gimbals a = *fsw::Distribute(Eigen::Vector3d::Zero(), std::abs(D) < 0.05 ? 0.05 : D);
        for (int k = 0; k < 4; ++k) g.push_back(a[k] * 180 / M_PI);
      }
      slews.push_back({a.normalized(), 120 * u01(rng), g});
    }
  }
  const std::vector<std::string> laws =
      mode == "baselines" ? std::vector<std::string>{"null_motion", "pseudo_inverse", "singularity_robust"}
                          : std::vector<std::string>{"null_motion"};
  std::map<std::string, Stats> stats;
  std::map<double, Stats> by_angle;
  for (const auto& law : laws) {
    for (size_t i = 0; i < slews.size(); ++i) {
      const Slew& s = slews[i];
      YAML::Node r = YAML::Clone(base);
      r["scenario"].remove("plots");
      const Eigen::Quaterniond q(Eigen::AngleAxisd(s.angle_deg * M_PI / 180, s.axis));
      const std::vector<double> target = {q.w(), q.x(), q.y(), q.z()};
      // Slew time: as fast as the guidance limits allow (rate or acceleration), then 20 s to settle.
      const double th = s.angle_deg * M_PI / 180;
      const double T = std::max(2 * th / (max_rate * M_PI / 180), std::sqrt(2 * M_PI * th / (max_accel * M_PI / 180)));
      r["scenario"]["duration_s"] = 1.0 + T + 20.0;
      YAML::Node plant = study::NodeNamed(r, "plant");
      plant["cmgs"]["gimbal_angles_deg"] = s.gimbals_deg;
      plant["write_truth_csv"] = false;
      YAML::Node f = study::NodeNamed(r, "fsw");
      f["target_q_LB"] = target;
      f["slew_duration_s"] = T;
      f["max_slew_rate_degps"] = max_rate * 1.0001;
      f["max_slew_accel_degps2"] = max_accel * 1.0001;
      f["steering"] = law;
      study::NodeNamed(r, "evaluator")["target_q_LB"] = target;
      study::NodeNamed(r, "evaluator")["settle_arcmin"] = pointing_arcmin;
      char label[64];
      std::snprintf(label, sizeof label, "%s%03zu", mode.c_str(), i);
      bool ok = false;
      std::string error;
      const nlohmann::json m = study::RunInProcess(r, out + "/" + law + "/" + label, &ok, &error);
      const double err = m.value("final_error_arcmin", 1e9), settle = m.value("slew_time_s", -1.0);
      const bool success = ok && err <= pointing_arcmin && settle >= 0;
      for (Stats* st : {&stats[law], &by_angle[s.angle_deg]}) {
        ++st->runs;
        if (success) ++st->success;
        st->min_psi.push_back(m.value("min_psi_from_slew_start", 0.0));
        st->final_psi.push_back(m.value("final_psi", 0.0));
        if (success) st->settle.push_back(settle);
        st->slew.push_back(T);
        st->peak_gimbal.push_back(m.value("max_gimbal_rate_degps", 0.0));
        st->peak_body.push_back(m.value("max_body_rate_degps", 0.0));
        st->final_err.push_back(err);
      }
      std::fprintf(csv, "%s,%s,%.3f,%.5f,%.5f,%.5f,%d,%d,%.5f,%.3f,%.3f,%.6f,%.3f,%.4f\n", label, law.c_str(), s.angle_deg,
                   s.axis.x(), s.axis.y(), s.axis.z(), ok, success, err, settle, T, m.value("min_psi", 0.0),
                   m.value("max_gimbal_rate_degps", 0.0), m.value("max_body_rate_degps", 0.0));
      if (!success) {
        std::printf("  %s %s: not settled (angle %.1f deg, final error %.2f arcmin, min Psi %.4f%s%s)\n", law.c_str(), label,
                    s.angle_deg, err, m.value("min_psi", 0.0), ok ? "" : ", error: ", error.c_str());
      }
    }
  }
  auto row = [](const std::string& name, const Stats& st) {
    std::printf("%-22s %4d runs  success %5.1f %%  min Psi from the slew start: min %.4f median %.3f  time to settle from the slew start [s]: median %.2f "
                "90%% %.2f max %.2f (reference slew: median %.2f max %.2f)  peak gimbal rate [deg/s]: median %.1f max %.1f  peak body rate [deg/s]: median %.2f  "
                "final error [arcmin]: median %.3f  final Psi: median %.3f min %.3f\n",
                name.c_str(), st.runs, 100.0 * st.success / std::max(1, st.runs),
                st.min_psi.empty() ? NAN : *std::min_element(st.min_psi.begin(), st.min_psi.end()),
                study::Percentile(st.min_psi, 0.5), study::Percentile(st.settle, 0.5), study::Percentile(st.settle, 0.9),
                study::Percentile(st.settle, 1.0), study::Percentile(st.slew, 0.5), study::Percentile(st.slew, 1.0), study::Percentile(st.peak_gimbal, 0.5), study::Percentile(st.peak_gimbal, 1.0),
                study::Percentile(st.peak_body, 0.5), study::Percentile(st.final_err, 0.5), study::Percentile(st.final_psi, 0.5),
                study::Percentile(st.final_psi, 0.0));
  };
  std::printf("\n");
  for (const auto& [law, st] : stats) row(law, st);
  if (mode == "agility") {
    for (const auto& [angle, st] : by_angle) row(std::to_string(static_cast<int>(angle)) + " deg", st);
  }
  std::fclose(csv);
  std::printf("table: %s/study.csv\n", out.c_str());
  return 0;
}
