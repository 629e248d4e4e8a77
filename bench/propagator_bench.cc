// Plant benchmarks (figures for the closing notes; not a test).
//   satsim-bench-plant [--years 7] [--rel-tol 1e-11]
// 1. Orbit: a Molniya orbit (a = 26,554 km, e = 0.72, i = 63.4 deg, w = 270 deg) for N years with
//    J2..J6, Sun and Moon: wall time, right-hand-side evaluations, and the final position difference
//    against the same run at rel_tol 1e-13; then in modified equinoctial elements (equinoctial.h) at
//    rel_tol 1e-9..1e-12 against the equinoctial 1e-13 run (bounded by its 1e-14 run) and Cowell's 1e-13.
// 2. Attitude + orbit in-process (the spacecraft plant) stepping at 1 Hz for 15 orbits of the SSO
//    720 km scenario: steps per second.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "satsim/astro/constants.h"
#include "satsim/astro/kepler.h"
#include "satsim/astro/equinoctial.h"
#include "satsim/astro/orbit_propagator.h"
#include "satsim/plant/spacecraft_plant.h"

using namespace satsim::plant;
using namespace satsim::astro;
using namespace satsim::constants;
using Clock = std::chrono::steady_clock;

namespace {

struct OrbitRun {
  Vec3 p_final;
  Vec3 v_final;
  double wall_s;
  long rhs;
};

// The same Molniya orbit in modified equinoctial elements (equinoctial.h).
OrbitRun MolniyaEquinoctial(double years, double rel_tol) {
  const OrbitalElements el{26554e3, 0.72, 63.4 * kDegToRad, 0.0, 270 * kDegToRad, 0.0};
  const CartesianState c = ElementsToCartesian(el, kEgm96_Mu);
  const auto start = Clock::now();
  EquinoctialPropagator prop({6, true, true}, Epoch::FromIsoUtc("2026-01-01T00:00:00Z"), {c.p_NB_N, c.v_NB_N, 1500.0}, rel_tol);
  prop.PropagateTo(years * 365.25 * 86400.0);
  return {prop.state().p_NB_N, prop.state().v_NB_N, std::chrono::duration<double>(Clock::now() - start).count(),
          prop.rhs_evaluations()};
}

OrbitRun Molniya(double years, double rel_tol) {
  const OrbitalElements el{26554e3, 0.72, 63.4 * kDegToRad, 0.0, 270 * kDegToRad, 0.0};
  const CartesianState c = ElementsToCartesian(el, kEgm96_Mu);
  const auto start = Clock::now();
  OrbitPropagator prop({6, true, true}, Epoch::FromIsoUtc("2026-01-01T00:00:00Z"), {c.p_NB_N, c.v_NB_N, 1500.0},
                       {rel_tol, 1e-3 * rel_tol / 1e-11, 1e-6 * rel_tol / 1e-11}, 0.0, /*find_events=*/false);
  prop.PropagateTo(years * 365.25 * 86400.0);
  return {prop.state().p_NB_N, prop.state().v_NB_N, std::chrono::duration<double>(Clock::now() - start).count(),
          prop.rhs_evaluations()};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"satsim plant benchmarks"};
  double years = 7, rel_tol = 1e-11;
  app.add_option("--years", years, "Molniya propagation length");
  app.add_option("--rel-tol", rel_tol, "relative tolerance of the timed run");
  CLI11_PARSE(app, argc, argv);

  const OrbitRun run = Molniya(years, rel_tol);
  const OrbitRun ref = Molniya(years, 1e-13);
  std::printf("Molniya %.1f years, J2..J6 + Sun + Moon, rel_tol %.0e: %.2f s wall, %ld rhs evaluations\n", years,
              rel_tol, run.wall_s, run.rhs);
  const OrbitalElements a = CartesianToElements({run.p_final, run.v_final}, kEgm96_Mu);
  const OrbitalElements b = CartesianToElements({ref.p_final, ref.v_final}, kEgm96_Mu);
  const double hp_a = a.semi_major_axis * (1 - a.eccentricity), hp_b = b.semi_major_axis * (1 - b.eccentricity);
  std::printf("  reference rel_tol 1e-13: %.2f s wall, %ld rhs evaluations\n", ref.wall_s, ref.rhs);
  std::printf("  final difference against the reference: position %.1f km (mostly along track), perigee height "
              "%.3f km, RAAN %.5f deg, semi-major axis %.3f km\n",
              (run.p_final - ref.p_final).norm() * 1e-3, (hp_a - hp_b) * 1e-3,
              std::remainder(a.raan - b.raan, 2 * M_PI) / kDegToRad, (a.semi_major_axis - b.semi_major_axis) * 1e-3);

  // Modified equinoctial elements: the same forces, tolerances from loose to tight, against two references
  // (Cowell at 1e-13 above, and the equinoctial form at 1e-13): their difference bounds the references' error.
  const OrbitRun mee_ref = MolniyaEquinoctial(years, 1e-13), mee_tight = MolniyaEquinoctial(years, 1e-14);
  std::printf("equinoctial elements, Molniya %.1f years, J2..J6 + Sun + Moon (the same forces):\n", years);
  std::printf("  references: equinoctial 1e-13 (%.2f s, %ld rhs) vs Cowell 1e-13: %.3f km apart; vs equinoctial 1e-14 "
              "(%.2f s): %.3f km apart (the equinoctial reference's own error is of that order)\n",
              mee_ref.wall_s, mee_ref.rhs, (mee_ref.p_final - ref.p_final).norm() * 1e-3, mee_tight.wall_s,
              (mee_ref.p_final - mee_tight.p_final).norm() * 1e-3);
  for (double tol : {1e-9, 1e-10, 1e-11, 1e-12}) {
    const OrbitRun m = MolniyaEquinoctial(years, tol);
    std::printf("  rel_tol %.0e: %.2f s wall, %ld rhs evaluations; final position vs equinoctial 1e-13 %.3f km, vs Cowell 1e-13 %.3f km\n",
                tol, m.wall_s, m.rhs, (m.p_final - mee_ref.p_final).norm() * 1e-3, (m.p_final - ref.p_final).norm() * 1e-3);
  }

  SpacecraftPlantConfig cfg;
  cfg.J0_B = Vec3(812 - 32, 587 - 16, 910 - 20).asDiagonal();
  cfg.panels = {true, 16, 8, 10};
  cfg.orbit.zonal_degree = 2;
  cfg.gravity_gradient = true;
  cfg.magnetic_torque = true;
  const CartesianState c = ElementsToCartesian({kWgs84_Re + 720e3, 0.0, 98.26 * kDegToRad, 0, 0, 0}, kEgm96_Mu);
  SpacecraftState s0;
  s0.p_NB_N = c.p_NB_N;
  s0.v_NB_N = c.v_NB_N;
  s0.mass = 1000;
  s0.w_NB_B = Vec3(0.001, 0.002, -0.001);
  SpacecraftPlant plant(cfg, Epoch::FromIsoUtc("2026-03-20T12:00:00Z"), s0);
  const int steps = static_cast<int>(15 * 5940.0);
  const auto start = Clock::now();
  for (int k = 1; k <= steps; ++k) {
    // A dipole that changes every 16 s, as the safe mode's magnetorquers do.
    SpacecraftInputs in;
    in.m_B = ((k / 16) % 2 ? 1.0 : -1.0) * Vec3(10, -5, 20);
    plant.AdvanceTo(int64_t(k) * 1'000'000'000LL, in);
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  std::printf("attitude + orbit (spacecraft plant with panels, J2, gravity gradient, magnetic torque), 1 Hz for 15 orbits: "
              "%d steps in %.2f s = %.0f steps/s (%ld rhs evaluations)\n",
              steps, wall, steps / wall, plant.rhs_evaluations());
  return 0;
}
