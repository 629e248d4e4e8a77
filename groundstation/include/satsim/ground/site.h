// A ground station as a place (docs/ground.md "The ground station as a place"): a site on the WGS-84
// ellipsoid with an elevation mask, the look angles of a spacecraft from it with the Earth's rotation
// (E = N turned by GMST, docs/frames.md), the visibility windows of a sampled trajectory, and one
// antenna's contact schedule over several spacecraft. No DDS: the ground_station node, the fleet
// evaluator and the tests call it.
//
// Frame letters (docs/frames.md): T is the station's antenna (a point), H its local horizon frame
// (x east, y north, z up along the ellipsoid's normal, i.e. geodetic).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "satsim/astro/epoch.h"
#include "satsim/astro/frames.h"

namespace satsim::ground {

using astro::Vec3;

struct GroundSite {
  double latitude_deg = 0;        // geodetic, north positive, [-90, 90]
  double longitude_deg = 0;       // east positive, [-180, 360)
  double height_m = 0;            // above the WGS-84 ellipsoid
  double elevation_mask_deg = 0;  // the antenna works at or above this elevation
};

// The site's position in the Earth-fixed frame, p_ET_E [m] (WGS-84: a = 6,378,137 m, f = 1/298.257223563).
Vec3 SitePosition_E(const GroundSite& site);
// The rotation from the local horizon frame H (east, north, up) to E: v_E = R_EH v_H.
astro::Mat3 HorizonToEarthFixed(const GroundSite& site);

struct LookAngles {
  double azimuth = 0;    // [rad] from north towards east, [0, 2 pi)
  double elevation = 0;  // [rad] above the local horizontal (the ellipsoid's tangent plane)
  double range = 0;      // [m]
};
// Look angles of a spacecraft at p_NB_N (inertial) from the site, with the Earth turned by gmst [rad]
// (astro::Epoch::Gmst): p_TB_H = R_EH^T (q_NE^-1 p_NB_N - p_ET_E). No refraction, no light time.
LookAngles LookAnglesOf(const GroundSite& site, double gmst, const Vec3& p_NB_N);

// One position-velocity sample of a trajectory (sim time [s] since the epoch, N frame).
struct TrajectorySample {
  double t = 0;
  Vec3 p_NB_N = Vec3::Zero();
  Vec3 v_NB_N = Vec3::Zero();
};
// Position at t by the cubic Hermite interpolant of the two samples around it (position and velocity at
// both ends: errors of millimetres at a minute's spacing on a low orbit). t outside the samples: throws.
Vec3 InterpolatePosition(const std::vector<TrajectorySample>& samples, double t);

struct VisibilityWindow {
  double aos = 0;                // [s] acquisition of signal: the elevation rises through the mask
  double los = 0;                // [s] loss of signal: the elevation falls through the mask
  double max_elevation = 0;      // [rad] highest elevation in the window (golden-section search near the best evaluation)
  bool starts_in_view = false;   // already above the mask at the first sample (aos = its time)
  bool ends_in_view = false;     // still above the mask at the last sample (los = its time)
};
// The windows of the samples' time span in which the spacecraft is at or above the site's mask. The
// elevation is evaluated at every sample (and the interpolant's midpoints); each crossing is refined by
// bisection to `tolerance` seconds. A pass that rises and sets between two evaluations is not seen: keep
// the spacing well below the shortest pass that matters (a minute for a low orbit).
std::vector<VisibilityWindow> FindVisibilityWindows(const GroundSite& site, const astro::Epoch& epoch,
                                                    const std::vector<TrajectorySample>& samples,
                                                    double tolerance = 0.01);

// One antenna, several spacecraft: the contact schedule.
struct ScheduleRule {
  double min_contact = 600;       // [s] a contact shorter than this is not started
  double max_contact = 3 * 3600;  // [s] a contact ends after this even in view, when another spacecraft waits
  double changeover = 120;        // [s] between two contacts (re-pointing, link set-up)
};
struct SpacecraftVisibility {
  uint16_t spacecraft_id = 0;
  std::vector<VisibilityWindow> windows;   // in time order, not overlapping
  double last_contact_end = -std::numeric_limits<double>::infinity();   // [s] before the schedule's start
};
struct ScheduledContact {
  uint16_t spacecraft_id = 0;
  double start = 0, end = 0;      // [s]
};
// The schedule over [t0, t1] by the rule (docs/ground.md): whenever the antenna is free, it serves, among
// the spacecraft in view for at least min_contact from now, the one whose last contact ended longest ago
// (never served: first; ties: lower id); the contact lasts until its window closes, or max_contact if
// another spacecraft is in view then; the antenna is free again changeover later. When nobody can be
// served, it waits for the next window. Contacts never overlap (by construction, and checked: throws
// std::logic_error otherwise).
std::vector<ScheduledContact> ScheduleContacts(std::vector<SpacecraftVisibility> fleet, double t0, double t1,
                                               const ScheduleRule& rule);

}  // namespace satsim::ground
