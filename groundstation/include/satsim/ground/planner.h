// Paper 002's orbit-maintenance planner (docs/ground.md): keeps the perigee height and the RAAN-drift
// deviation within their bounds with low-thrust transversal burns placed where the Sun limits allow the
// correction attitude. No DDS: the ground node and the studies call it.
//
// Rules (each solved on its own, then combined in this order):
//   1. h_pi is predicted to leave its band while the RAAN drift is fine: an apogee burn on the allowed
//      orbit nearest before the violation (else the first allowed one after it), sized to put h_pi at the
//      far side of the band minus a margin (a full swing: no over-correction, the fewest burns);
//   2. the RAAN-drift deviation is predicted to leave its bound while h_pi is fine: as early as possible,
//      move h_pi within its band in the direction that slows the deviation (dOmega/dt ~ -cos i / p^2);
//   3. both leave in the same direction: as early as possible, and rule 1 again if that is not enough.
// Every apogee burn is followed by a period compensation near the next perigee (when allowed there).
// The spacecraft is assumed to carry thrusters along both directions of body Y and body Z, so any allowed
// correction attitude can give either sign.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "satsim/ground/sun_arcs.h"
#include "satsim/ground/allowed_orbits.h"
#include "satsim/astro/epoch.h"
#include "satsim/astro/orbit_propagator.h"

namespace satsim::ground {

struct MaintenanceConfig {
  double hp_min_km = 1000, hp_max_km = 1120;      // perigee-height band
  double hp_margin_km = 10;                        // a correction aims this far inside the far bound
  double raan_dev_max_deg = 1.0;                   // |RAAN-drift deviation| bound
  double nominal_raan_rate = 0;                    // [rad/s] the maintained drift (0: the mean of the first 30 days)
  double thrust = 1.0;                             // [N]
  double isp = 220;                                // [s]
  double max_burn = 4 * 3600;                      // [s] one burn at most (longer corrections are split)
  bool compensate_period = true;                   // the perigee burn after each apogee burn
  double lead_time = 2 * 86400;                    // [s] no burn earlier than this after planning
  double horizon = 60 * 86400;                     // [s] prediction horizon of one planning cycle
  SunLimits limits;
  double limit_margin = 0.5 * M_PI / 180;         // [rad] the planner keeps this far inside the Sun limits
                                                   // (the geometry moves during a burn of hours)
  CorrectionWindows windows;
  astro::OrbitForces forces{6, true, true};
};

struct PlannedBurn {
  double t_start = 0;        // [s] since the epoch
  double duration = 0;       // [s]
  double dv = 0;             // [m/s] along +t (> 0 prograde, < 0 retrograde)
  bool at_apogee = true;     // false: the period compensation near the perigee
  std::string attitude;      // "+Y", "-Y", "+Z", "-Z": the body axis along +t (sun_arcs.h)
  std::string rule;          // "1: h_pi high", "2: RAAN", "period", ...
  double predicted_hp_km = 0;   // h_pi predicted at the burn (before it)
};

struct OrbitSample {
  double t = 0;              // [s] ascending node
  astro::OrbitalElements el;
  double hp_km = 0, raan_dev_deg = 0;
  std::string apogee_attitudes, perigee_attitudes;
  double t_apogee = 0, t_next_perigee = 0;   // [s] of this revolution
};

// The cost of a series of burns flown in order: the sum of |dv| [m/s] and the propellant [kg] (the rocket
// equation from the mass each burn starts with).
struct BurnsCost {
  double total_dv = 0;
  double propellant = 0;
};
BurnsCost CostOfBurns(const std::vector<PlannedBurn>& burns, double thrust, double isp, double m0);

// What the RAAN-drift deviation is counted from, as the maintenance takes it: the RAAN and time of the
// first ascending node after the start, and the nominal drift (cfg.nominal_raan_rate, else the mean drift
// of the first 30 days without corrections: J2..J6 and the Sun and Moon together).
struct MaintenanceReference {
  double raan_ref = 0;   // [rad]
  double t_ref = 0;      // [s]
  double rate = 0;       // [rad/s]
};
MaintenanceReference ReferenceOf(const astro::Epoch& epoch, const astro::OrbitState& start, const MaintenanceConfig& cfg);

// A revolution's sample at its ascending node: osculating elements, h_pi, RAAN-drift deviation.
OrbitSample NodeSample(const astro::OrbitEventRecord& node, const MaintenanceReference& ref);

// The bounds over a series of revolutions.
struct BoundsSummary {
  double hp_min_km = 0, hp_max_km = 0, raan_dev_max_deg = 0;
  int bound_violations = 0;   // revolutions outside the h_pi band or the RAAN-drift bound
};
BoundsSummary SummarizeBounds(const std::vector<OrbitSample>& orbits, const MaintenanceConfig& cfg);

// The per-revolution prediction from a state at t0 (burns already in `burns` are executed on the way).
std::vector<OrbitSample> PredictOrbits(const astro::Epoch& epoch, const astro::OrbitState& state, double t0, double t1,
                                       const MaintenanceConfig& cfg, double nominal_raan_rate, double raan_ref,
                                       double t_ref, const std::vector<PlannedBurn>& burns = {});

// Executes a burn on a propagator: thrust along +-t re-aimed every `aim_step`, with the mass flow.
void ExecuteBurn(astro::OrbitPropagator& prop, const PlannedBurn& b, double thrust, double isp, double aim_step = 60);

// Plans the burns of one cycle [t0, t0 + horizon] from the state at t0. raan_ref/t_ref: the RAAN and time
// the deviation is counted from (the start of the maintenance).
std::vector<PlannedBurn> PlanCorrections(const astro::Epoch& epoch, const astro::OrbitState& state, double t0,
                                         const MaintenanceConfig& cfg, double nominal_raan_rate, double raan_ref,
                                         double t_ref, bool naive = false);

// The burns of a plan made at t that one planning cycle commits to (the one rule of the library's loop and the
// ground station, docs/ground.md): those starting in [t, t_cycle_end + lead_time) — the next cycle, planning at
// t_cycle_end, could place none of them earlier than t_cycle_end + lead_time — and the period compensation that
// follows a committed apogee burn. `last_cycle`: the run ends at t_cycle_end (nothing beyond it).
std::vector<PlannedBurn> BurnsOfCycle(const std::vector<PlannedBurn>& plan, double t, double t_cycle_end,
                                      double lead_time, bool last_cycle);
// When the next cycle plans: at t_cycle_end, or after the last committed burn if that ends later (its
// prediction must start from the orbit the burns made).
double NextPlanningTime(const std::vector<PlannedBurn>& committed, double t_cycle_end);

// [s] time from true anomaly nu0 forward to nu1 on the Keplerian orbit el.
double TimeBetweenTrueAnomalies(const astro::OrbitalElements& el, double nu0, double nu1, double mu);

}  // namespace satsim::ground

namespace satsim::ground {

// The planner's loop closed on a propagated truth orbit, without DDS (the reference of the maintenance
// scenario): every `cycle` the planner plans from the true state, the burns of the cycle are executed
// (thrust along +-t, the correction attitude held ideally), and the Sun limits are checked from the true
// state during every burn.
struct MaintenanceResult {
  std::vector<OrbitSample> orbits;     // the true orbit, per revolution
  std::vector<PlannedBurn> burns;      // executed
  double hp_min_km = 0, hp_max_km = 0, raan_dev_max_deg = 0;
  int bound_violations = 0;            // revolutions outside a bound
  int sun_constraint_violations = 0;   // checks during burns that broke a Sun limit
  double total_dv = 0;                 // [m/s]
  double propellant = 0;               // [kg]
  double nominal_raan_rate = 0;        // [rad/s]
};
MaintenanceResult SimulateMaintenance(const astro::Epoch& epoch, const astro::OrbitalElements& initial, double mass,
                                      const MaintenanceConfig& cfg, double years, double cycle, bool plan, bool naive,
                                      const std::function<void(double)>& progress = nullptr);

}  // namespace satsim::ground
