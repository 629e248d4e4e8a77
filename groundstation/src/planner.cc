#include "satsim/ground/planner.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "satsim/ground/burn_effects.h"
#include "satsim/astro/constants.h"
#include "satsim/astro/ephemeris.h"

namespace satsim::ground {

namespace {
constexpr double kMu = constants::kEgm96_Mu;
constexpr double kTwoPi = 2 * M_PI;

double Wrap(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0 ? a + kTwoPi : a;
}

double MeanAnomaly(double nu, double e) {
  const double E = 2 * std::atan(std::sqrt((1 - e) / (1 + e)) * std::tan(nu / 2));
  return E - e * std::sin(E);
}

// A burn of dv centred on t_center, cut to `longest` seconds (its dv scaled down with it).
PlannedBurn MakeBurn(double dv, double t_center, double longest, bool at_apogee, const std::string& attitudes,
                     const std::string& rule, double hp_km, const MaintenanceConfig& cfg, double mass) {
  BurnCost cost = BurnCostOf(dv, cfg.thrust, cfg.isp, mass);
  if (cost.duration > longest) {
    dv *= longest / cost.duration;
    cost = BurnCostOf(dv, cfg.thrust, cfg.isp, mass);
  }
  PlannedBurn b;
  b.duration = cost.duration;
  b.t_start = t_center - 0.5 * b.duration;
  b.dv = dv;
  b.at_apogee = at_apogee;
  b.attitude = attitudes.substr(0, 2);
  b.rule = rule;
  b.predicted_hp_km = hp_km;
  return b;
}

double HpKm(const astro::OrbitalElements& el) {
  return (el.semi_major_axis * (1 - el.eccentricity) - constants::kWgs84_Re) * 1e-3;
}
// The revolution's sample at its ascending node: elements, h_pi, RAAN-drift deviation.
OrbitSample NodeSample(const astro::OrbitEventRecord& ev, double raan_ref, double rate, double t_ref) {
  OrbitSample s;
  s.t = ev.t;
  s.el = astro::CartesianToElements({ev.state.p_NB_N, ev.state.v_NB_N}, kMu);
  s.hp_km = HpKm(s.el);
  s.raan_dev_deg = std::remainder(s.el.raan - raan_ref - rate * (ev.t - t_ref), kTwoPi) * 180 / M_PI;
  return s;
}
}  // namespace

BurnsCost CostOfBurns(const std::vector<PlannedBurn>& burns, double thrust, double isp, double m0) {
  BurnsCost c;
  double mass = m0;
  for (const auto& b : burns) {
    const BurnCost one = BurnCostOf(b.dv, thrust, isp, mass);
    mass -= one.propellant;
    c.total_dv += std::abs(b.dv);
    c.propellant += one.propellant;
  }
  return c;
}

OrbitSample NodeSample(const astro::OrbitEventRecord& node, const MaintenanceReference& ref) {
  return NodeSample(node, ref.raan_ref, ref.rate, ref.t_ref);
}

MaintenanceReference ReferenceOf(const astro::Epoch& epoch, const astro::OrbitState& start, const MaintenanceConfig& cfg) {
  const auto first = PredictOrbits(epoch, start, 0, 30 * 86400, cfg, 0, 0, 0);
  if (first.size() < 2) throw std::runtime_error("fewer than two ascending nodes within 30 days");
  MaintenanceReference r;
  r.raan_ref = first.front().el.raan;
  r.t_ref = first.front().t;
  const double mean_rate = std::remainder(first.back().el.raan - r.raan_ref, kTwoPi) / (first.back().t - r.t_ref);
  r.rate = cfg.nominal_raan_rate != 0 ? cfg.nominal_raan_rate : mean_rate;
  return r;
}

BoundsSummary SummarizeBounds(const std::vector<OrbitSample>& orbits, const MaintenanceConfig& cfg) {
  BoundsSummary b;
  b.hp_min_km = orbits.empty() ? 0 : 1e30;
  b.hp_max_km = orbits.empty() ? 0 : -1e30;
  for (const auto& o : orbits) {
    b.hp_min_km = std::min(b.hp_min_km, o.hp_km);
    b.hp_max_km = std::max(b.hp_max_km, o.hp_km);
    b.raan_dev_max_deg = std::max(b.raan_dev_max_deg, std::abs(o.raan_dev_deg));
    b.bound_violations += o.hp_km < cfg.hp_min_km || o.hp_km > cfg.hp_max_km ||
                          std::abs(o.raan_dev_deg) > cfg.raan_dev_max_deg;
  }
  return b;
}

std::vector<PlannedBurn> BurnsOfCycle(const std::vector<PlannedBurn>& plan, double t, double t_cycle_end,
                                      double lead_time, bool last_cycle) {
  const double limit = last_cycle ? t_cycle_end : t_cycle_end + lead_time;
  std::vector<PlannedBurn> out;
  bool previous_committed = false;
  for (const auto& b : plan) {
    const bool in_window = b.t_start >= t && b.t_start < limit;
    const bool compensation = !b.at_apogee && previous_committed && (!last_cycle || b.t_start < t_cycle_end);
    previous_committed = (in_window || compensation) && b.t_start >= t;
    if (previous_committed) out.push_back(b);
  }
  return out;
}

double NextPlanningTime(const std::vector<PlannedBurn>& committed, double t_cycle_end) {
  double t = t_cycle_end;
  for (const auto& b : committed) t = std::max(t, b.t_start + b.duration);
  return t;
}

double TimeBetweenTrueAnomalies(const astro::OrbitalElements& el, double nu0, double nu1, double mu) {
  const double n = std::sqrt(mu / std::pow(el.semi_major_axis, 3));
  // Mean anomaly is monotonic in nu within one revolution; handle nu = pi exactly (tan(pi/2)).
  auto M = [&](double nu) {
    nu = Wrap(nu);
    if (std::abs(nu - M_PI) < 1e-12) return M_PI;
    const double m = MeanAnomaly(nu, el.eccentricity);
    return m < 0 ? m + kTwoPi : m;
  };
  double dM = M(nu1) - M(nu0);
  if (dM <= 0) dM += kTwoPi;
  return dM / n;
}

void ExecuteBurn(astro::OrbitPropagator& prop, const PlannedBurn& b, double thrust, double isp, double aim_step) {
  prop.PropagateTo(b.t_start);
  const double ve = isp * constants::kStandardGravity;
  const double t_end = b.t_start + b.duration;
  const double sign = b.dv >= 0 ? 1.0 : -1.0;
  for (double t = b.t_start; t < t_end - 1e-9;) {
    const double t_next = std::min(t + aim_step, t_end);
    const auto& s = prop.state();
    const astro::Vec3 t_hat = s.p_NB_N.cross(s.v_NB_N).cross(s.p_NB_N).normalized();
    prop.SetThrust(sign * thrust * t_hat, thrust / ve);
    prop.PropagateTo(t_next);
    t = t_next;
  }
  prop.SetThrust(astro::Vec3::Zero(), 0.0);
}

std::vector<OrbitSample> PredictOrbits(const astro::Epoch& epoch, const astro::OrbitState& state, double t0, double t1,
                                       const MaintenanceConfig& cfg, double nominal_raan_rate, double raan_ref,
                                       double t_ref, const std::vector<PlannedBurn>& burns) {
  astro::OrbitPropagator prop(cfg.forces, epoch, state, {}, t0, /*find_events=*/true);
  std::vector<PlannedBurn> todo;
  for (const auto& b : burns) {
    if (b.t_start >= t0) todo.push_back(b);
  }
  std::sort(todo.begin(), todo.end(), [](const auto& a, const auto& b) { return a.t_start < b.t_start; });
  std::vector<OrbitSample> out;
  std::vector<astro::OrbitEventRecord> events;
  size_t next_burn = 0;
  auto take = [&]() {
    for (const auto& ev : events) {
      if (ev.kind != astro::OrbitEventKind::kAscendingNode) continue;
      OrbitSample s = NodeSample(ev, raan_ref, nominal_raan_rate, t_ref);
      const double nu_node = Wrap(-s.el.arg_perigee);
      s.t_apogee = s.t + TimeBetweenTrueAnomalies(s.el, nu_node, M_PI, kMu);
      s.t_next_perigee = s.t_apogee + TimeBetweenTrueAnomalies(s.el, M_PI, 0.0, kMu);
      auto sun_at = [&](double t) {
        const Vec3 u = astro::SunPositionN(epoch, static_cast<int64_t>(std::llround(t * 1e9))).normalized();
        return SunAnglesOf(SunInOrbitPlaneFrame(u, s.el.raan, s.el.inclination, s.el.arg_perigee));
      };
      const SunLimits planning{cfg.limits.delta + cfg.limit_margin, cfg.limits.psi - cfg.limit_margin};
      s.apogee_attitudes = AttitudesCovering(sun_at(s.t_apogee), planning, M_PI, cfg.windows.apogee_half_width);
      s.perigee_attitudes = AttitudesCovering(sun_at(s.t_next_perigee), planning, 0.0, cfg.windows.perigee_half_width);
      out.push_back(s);
    }
    events.clear();
  };
  for (double t = t0; t < t1;) {
    double t_next = std::min(t + 86400.0, t1);
    if (next_burn < todo.size() && todo[next_burn].t_start < t_next) {
      prop.PropagateTo(todo[next_burn].t_start, &events);
      take();
      ExecuteBurn(prop, todo[next_burn], cfg.thrust, cfg.isp);
      t = prop.time();
      ++next_burn;
      continue;
    }
    prop.PropagateTo(t_next, &events);
    take();
    t = t_next;
  }
  return out;
}

std::vector<PlannedBurn> PlanCorrections(const astro::Epoch& epoch, const astro::OrbitState& state, double t0,
                                         const MaintenanceConfig& cfg, double nominal_raan_rate, double raan_ref,
                                         double t_ref, bool naive) {
  std::vector<PlannedBurn> burns;
  const double earliest = t0 + cfg.lead_time;
  // Set when h_pi already sits where the RAAN rule would put it: the RAAN bound cannot be helped from the
  // h_pi band any more in this cycle, and only h_pi is kept (no train of ever smaller burns).
  bool raan_saturated = false;
  for (int iteration = 0; iteration < 12; ++iteration) {
    const auto orbits =
        PredictOrbits(epoch, state, t0, t0 + cfg.horizon, cfg, nominal_raan_rate, raan_ref, t_ref, burns);
    // Only after the last planned burn: what comes before it is settled.
    const double settled = burns.empty() ? earliest : burns.back().t_start + burns.back().duration;
    int k = -1;
    bool hp_high = false, hp_low = false, raan_v = false;
    for (size_t i = 0; i < orbits.size(); ++i) {
      const auto& o = orbits[i];
      if (o.t_apogee < settled) continue;
      hp_high = o.hp_km > cfg.hp_max_km;
      hp_low = o.hp_km < cfg.hp_min_km;
      raan_v = !naive && !raan_saturated && std::abs(o.raan_dev_deg) > cfg.raan_dev_max_deg;
      if (hp_high || hp_low || raan_v) {
        k = static_cast<int>(i);
        break;
      }
    }
    if (k < 0) break;
    auto allowed = [&](int i) { return !orbits[i].apogee_attitudes.empty() && orbits[i].t_apogee - 3600 >= settled; };
    int j = -1;
    double target = 0;
    std::string rule;
    const double dev = orbits[k].raan_dev_deg;
    // Lowering h_pi shortens p and speeds the (negative) regression: it lowers the deviation.
    const bool raan_wants_lower = dev > 0, raan_same_direction = raan_v && ((hp_high && dev > 0) || (hp_low && dev < 0));
    if (naive) {
      for (int i = k; i < static_cast<int>(orbits.size()) && j < 0; ++i) {
        if (allowed(i)) j = i;
      }
      target = 0.5 * (cfg.hp_min_km + cfg.hp_max_km);
      rule = "naive";
    } else if ((hp_high || hp_low) && !raan_same_direction) {   // rule 1: nearest allowed orbit before k
      // (h_pi is sampled at the node, before the apogee of the same revolution: burn on an earlier one)
      for (int i = k - 1; i >= 0 && j < 0; --i) {
        if (allowed(i)) j = i;
      }
      for (int i = k; i < static_cast<int>(orbits.size()) && j < 0; ++i) {
        if (allowed(i)) j = i;
      }
      target = hp_high ? cfg.hp_min_km + cfg.hp_margin_km : cfg.hp_max_km - cfg.hp_margin_km;
      rule = hp_high ? "1: h_pi high" : "1: h_pi low";
    } else {   // rules 2 and 3: as early as possible
      for (int i = 0; i < static_cast<int>(orbits.size()) && j < 0; ++i) {
        if (allowed(i)) j = i;
      }
      const bool lower = raan_same_direction ? hp_high : raan_wants_lower;
      target = lower ? cfg.hp_min_km + cfg.hp_margin_km : cfg.hp_max_km - cfg.hp_margin_km;
      rule = raan_same_direction ? "3: h_pi and RAAN" : "2: RAAN";
    }
    if (j < 0) break;   // no allowed orbit within the horizon: the next cycle tries again
    const OrbitSample& o = orbits[j];
    const double dhp = (target - o.hp_km) * 1e3;
    if (std::abs(dhp) < 5e3) {   // less than 5 km to gain
      if (raan_v && !(hp_high || hp_low)) {
        raan_saturated = true;   // the RAAN bound is out of reach of the band: keep h_pi only
        continue;
      }
      break;
    }
    const ImpulseEffect per_mps = TransversalImpulseEffect(o.el, M_PI, 1.0, kMu);
    double dv = dhp / per_mps.dr_perigee;
    // A burn stays inside the window where its attitude was checked (and within max_burn for the apogee);
    // a longer correction is split (the rest comes in the next iterations, on later orbits).
    const double w_a = cfg.windows.apogee_half_width, w_p = cfg.windows.perigee_half_width;
    const PlannedBurn b = MakeBurn(dv, o.t_apogee, std::min(cfg.max_burn, TimeBetweenTrueAnomalies(o.el, M_PI - w_a, M_PI + w_a, kMu)),
                                   true, o.apogee_attitudes, rule, o.hp_km, cfg, state.mass);
    burns.push_back(b);
    if (cfg.compensate_period && !naive && !o.perigee_attitudes.empty()) {
      // The period change of the apogee burn, undone at the next perigee (as much as fits in its window).
      const double dv_p = -per_mps.dperiod * b.dv / TransversalImpulseEffect(o.el, 0.0, 1.0, kMu).dperiod;
      burns.push_back(MakeBurn(dv_p, o.t_next_perigee, TimeBetweenTrueAnomalies(o.el, -w_p, w_p, kMu), false,
                               o.perigee_attitudes, "period", o.hp_km, cfg, state.mass));
    }
  }
  return burns;
}

}  // namespace satsim::ground

namespace satsim::ground {

MaintenanceResult SimulateMaintenance(const astro::Epoch& epoch, const astro::OrbitalElements& initial, double mass,
                                      const MaintenanceConfig& cfg, double years, double cycle, bool plan, bool naive,
                                      const std::function<void(double)>& progress) {
  const astro::CartesianState c0 = astro::ElementsToCartesian(initial, kMu);
  const astro::OrbitState s0{c0.p_NB_N, c0.v_NB_N, mass};
  const MaintenanceReference ref = ReferenceOf(epoch, s0, cfg);
  const double raan_ref = ref.raan_ref, t_ref = ref.t_ref, rate = ref.rate;
  MaintenanceResult r;
  r.nominal_raan_rate = rate;
  astro::OrbitPropagator truth(cfg.forces, epoch, s0, {}, 0.0, /*find_events=*/true);
  std::vector<astro::OrbitEventRecord> events;
  auto collect = [&]() {
    for (const auto& ev : events) {
      if (ev.kind != astro::OrbitEventKind::kAscendingNode) continue;
      r.orbits.push_back(NodeSample(ev, raan_ref, rate, t_ref));
    }
    events.clear();
  };
  auto check_sun = [&](const PlannedBurn& b) {
    const auto& st = truth.state();
    const astro::OrbitalElements el = astro::CartesianToElements({st.p_NB_N, st.v_NB_N}, kMu);
    const Vec3 u = astro::SunPositionN(epoch, static_cast<int64_t>(std::llround(truth.time() * 1e9))).normalized();
    const Vec3 u_A = SunInOrbitPlaneFrame(u, el.raan, el.inclination, el.arg_perigee);
    CorrectionAttitude a = CorrectionAttitude::kYAlongTransversal;
    for (CorrectionAttitude x : kAllCorrectionAttitudes) {
      if (Name(x) == b.attitude) a = x;
    }
    if (!LimitsHold(a, u_A, el.true_anomaly, cfg.limits)) {
      ++r.sun_constraint_violations;
      const SunAngles sa = SunAnglesOf(u_A);
      spdlog::warn("t = {:.0f} s: attitude {} breaks a Sun limit at true anomaly {:.2f} deg (S1 {:.2f}, S2 {:.2f} deg)",
                   truth.time(), b.attitude, el.true_anomaly * 180 / M_PI, sa.S1 * 180 / M_PI, sa.S2 * 180 / M_PI);
    }
  };
  const double t_end = years * 365.25 * 86400;
  for (double t = 0; t < t_end;) {
    const double t_cycle_end = std::min(t + cycle, t_end);
    std::vector<PlannedBurn> burns;
    if (plan) {
      burns = BurnsOfCycle(PlanCorrections(epoch, truth.state(), t, cfg, rate, raan_ref, t_ref, naive), t, t_cycle_end,
                           cfg.lead_time, t_cycle_end >= t_end);
    }
    const double t_next = std::min(NextPlanningTime(burns, t_cycle_end), t_end);
    for (const auto& b : burns) {
      truth.PropagateTo(b.t_start, &events);
      collect();
      // Execute in five parts, checking the Sun limits from the true state at each part's start and at the end.
      PlannedBurn part = b;
      part.duration = b.duration / 5;
      for (int i = 0; i < 5; ++i) {
        part.t_start = b.t_start + i * part.duration;
        check_sun(b);
        ExecuteBurn(truth, part, cfg.thrust, cfg.isp);
      }
      check_sun(b);
      r.burns.push_back(b);
      r.total_dv += std::abs(b.dv);
    }
    truth.PropagateTo(t_next, &events);
    collect();
    if (progress) progress(t_next / t_end);
    t = t_next;
  }
  r.propellant = mass - truth.state().mass;
  const BoundsSummary b = SummarizeBounds(r.orbits, cfg);
  r.hp_min_km = b.hp_min_km;
  r.hp_max_km = b.hp_max_km;
  r.raan_dev_max_deg = b.raan_dev_max_deg;
  r.bound_violations = b.bound_violations;
  return r;
}

}  // namespace satsim::ground
