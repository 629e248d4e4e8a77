#include "satsim/ground/allowed_orbits.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "satsim/astro/constants.h"
#include "satsim/astro/ephemeris.h"

namespace satsim::ground {

double J2NodeRate(const astro::OrbitalElements& el) {
  const double a = el.semi_major_axis, p = a * (1 - el.eccentricity * el.eccentricity);
  const double n = std::sqrt(constants::kEgm96_Mu / (a * a * a));
  return -1.5 * n * constants::kEgm96_J2 * std::pow(constants::kEgm96_Re / p, 2) * std::cos(el.inclination);
}

AllowedSeries AllowedOrbitSeries(const astro::Epoch& epoch, const astro::OrbitalElements& initial,
                                 const AllowedSeriesOptions& options, const std::function<void(double)>& progress) {
  using constants::kEgm96_Mu;
  const astro::CartesianState c0 = astro::ElementsToCartesian(initial, kEgm96_Mu);
  // One sample per revolution, at its ascending node (root-found): osculating elements taken at the same
  // place of every revolution, so that the series shows the secular and long-period motion.
  astro::OrbitPropagator prop(options.forces, epoch, {c0.p_NB_N, c0.v_NB_N, options.mass}, {}, 0.0, /*find_events=*/true);
  const double t_end = options.years * 365.25 * 86400.0;
  AllowedSeries out;
  // The nominal drift: first-order J2 at the first revolution's elements (taken at its node, like every
  // sample: the scenario's initial elements are osculating at another place of the orbit).
  double node_rate = 0;
  double raan0 = 0, raan_unwrapped = 0, raan_prev = 0, t0 = 0;
  double next_report = 0;
  int both = 0, apogee = 0, perigee = 0;
  std::vector<astro::OrbitEventRecord> events;
  for (double t = 0; t < t_end;) {
    t = std::min(t + 86400.0, t_end);
    events.clear();
    prop.PropagateTo(t, &events);
    for (const auto& ev : events) {
      if (ev.kind != astro::OrbitEventKind::kAscendingNode) continue;
      const astro::OrbitalElements el = astro::CartesianToElements({ev.state.p_NB_N, ev.state.v_NB_N}, kEgm96_Mu);
      if (!(el.eccentricity < 1.0) || el.semi_major_axis <= 0) throw std::runtime_error("the orbit is no longer elliptic");
      const Vec3 u_sun_N = astro::SunPositionN(epoch, static_cast<int64_t>(std::llround(ev.t * 1e9))).normalized();
      const SunAngles sun = SunAnglesOf(SunInOrbitPlaneFrame(u_sun_N, el.raan, el.inclination, el.arg_perigee));
      OrbitAllowance o;
      o.orbit = static_cast<int>(out.orbits.size());
      o.t = ev.t;
      o.S1 = sun.S1;
      o.S2 = sun.S2;
      o.apogee_attitudes = AttitudesCovering(sun, options.limits, M_PI, options.windows.apogee_half_width);
      o.perigee_attitudes = AttitudesCovering(sun, options.limits, 0.0, options.windows.perigee_half_width);
      o.apogee = !o.apogee_attitudes.empty();
      o.perigee = !o.perigee_attitudes.empty();
      o.perigee_height_km = (el.semi_major_axis * (1 - el.eccentricity) - constants::kWgs84_Re) * 1e-3;
      o.raan_deg = el.raan * 180 / M_PI;
      if (out.orbits.empty()) {
        raan0 = raan_unwrapped = raan_prev = el.raan;
        t0 = ev.t;
        node_rate = J2NodeRate(el);
        out.nominal_raan_rate_degpd = node_rate * 86400 * 180 / M_PI;
      } else {
        raan_unwrapped += std::remainder(el.raan - raan_prev, 2 * M_PI);
        raan_prev = el.raan;
      }
      o.raan_drift_deviation_deg = (raan_unwrapped - raan0 - node_rate * (ev.t - t0)) * 180 / M_PI;
      o.arg_perigee_deg = el.arg_perigee * 180 / M_PI;
      o.inclination_deg = el.inclination * 180 / M_PI;
      o.period_s = 2 * M_PI * std::sqrt(std::pow(el.semi_major_axis, 3) / kEgm96_Mu);
      both += o.apogee && o.perigee;
      apogee += o.apogee;
      perigee += o.perigee;
      out.orbits.push_back(o);
    }
    if (progress && t >= next_report) {
      progress(t / t_end);
      next_report += t_end / 20;
    }
  }
  const double n = static_cast<double>(out.orbits.size());
  out.allowed_fraction = n > 0 ? both / n : 0;
  out.apogee_fraction = n > 0 ? apogee / n : 0;
  out.perigee_fraction = n > 0 ? perigee / n : 0;
  return out;
}

void WriteAllowedSeriesCsv(const AllowedSeries& s, const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + path);
  std::fprintf(f, "orbit,t_days,S1_deg,S2_deg,apogee_allowed,perigee_allowed,both_allowed,apogee_attitudes,"
                  "perigee_attitudes,perigee_height_km,raan_deg,arg_perigee_deg,inclination_deg,period_s,"
                  "raan_drift_deviation_deg\n");
  for (const auto& o : s.orbits) {
    std::fprintf(f, "%d,%.6f,%.4f,%.4f,%d,%d,%d,%s,%s,%.3f,%.5f,%.5f,%.5f,%.3f,%.5f\n", o.orbit, o.t / 86400.0,
                 o.S1 * 180 / M_PI, o.S2 * 180 / M_PI, o.apogee, o.perigee, o.apogee && o.perigee,
                 o.apogee_attitudes.c_str(), o.perigee_attitudes.c_str(), o.perigee_height_km, o.raan_deg,
                 o.arg_perigee_deg, o.inclination_deg, o.period_s, o.raan_drift_deviation_deg);
  }
  // (A library without the runtime's file helpers: the stream's error state and the close are checked here.)
  const bool failed = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || failed) throw std::runtime_error("writing " + path + " failed (disk full?)");
}

}  // namespace satsim::ground
