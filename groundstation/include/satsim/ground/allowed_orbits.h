// Paper 002's allowed-orbit series (its figure 6): orbit by orbit over years, can the correction attitude
// be held near the apogee and near the perigee? The orbit is predicted with the plant's propagator
// (J2..J6, Sun and Moon: the lunisolar perturbations move the orbit plane and the perigee), the Sun with
// the plant's ephemeris. No DDS.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "satsim/ground/sun_arcs.h"
#include "satsim/astro/epoch.h"
#include "satsim/astro/kepler.h"
#include "satsim/astro/orbit_propagator.h"

namespace satsim::ground {

struct CorrectionWindows {
  double apogee_half_width = 20.0 * M_PI / 180;    // [rad] of true anomaly about the apogee (burns of hours)
  double perigee_half_width = 10.0 * M_PI / 180;   // [rad] about the perigee (period compensation)
};

struct AllowedSeriesOptions {
  double years = 7.0;
  SunLimits limits;
  CorrectionWindows windows;
  astro::OrbitForces forces{6, true, true};   // J2..J6 + Sun + Moon
  double mass = 1500.0;                       // [kg] (gravity only: no effect on the orbit)
};

struct OrbitAllowance {
  int orbit = 0;             // revolution number from 0
  double t = 0;              // [s] since the epoch: the revolution's ascending node
  double S1 = 0, S2 = 0;     // [rad] the Sun in the orbit-plane frame A
  bool apogee = false;       // some correction attitude holds over the apogee window
  bool perigee = false;      // ... over the perigee window
  std::string apogee_attitudes, perigee_attitudes;   // which ("+Y -Z", ...)
  // Osculating elements at the node.
  double perigee_height_km = 0, raan_deg = 0, arg_perigee_deg = 0, inclination_deg = 0, period_s = 0;
  // [deg] RAAN-drift deviation: Omega(t) - Omega(0) - dOmega/dt_nominal t, with the first-order J2 drift of
  // the first revolution (paper 002: per orbit dOmega = 3 C20 pi R^2 cos i / p^2, C20 = -J2) as the nominal.
  double raan_drift_deviation_deg = 0;
};

struct AllowedSeries {
  std::vector<OrbitAllowance> orbits;
  double allowed_fraction = 0;           // orbits allowed at the apogee and at the perigee / all
  double apogee_fraction = 0, perigee_fraction = 0;
  double nominal_raan_rate_degpd = 0;   // [deg/day] the nominal drift the deviation is measured from
};

// [rad/s] the first-order J2 drift of the ascending node: -3/2 n J2 (R/p)^2 cos i.
double J2NodeRate(const astro::OrbitalElements& el);

// progress(done_fraction) is called now and then.
AllowedSeries AllowedOrbitSeries(const astro::Epoch& epoch, const astro::OrbitalElements& initial,
                                 const AllowedSeriesOptions& options,
                                 const std::function<void(double)>& progress = nullptr);

// Writes the series as CSV (one row per orbit, angles in degrees).
void WriteAllowedSeriesCsv(const AllowedSeries& s, const std::string& path);

}  // namespace satsim::ground
