// The ground station as a place: geometry and one antenna's schedule (site.h, docs/ground.md).
#include "satsim/ground/site.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "satsim/astro/constants.h"

namespace satsim::ground {

namespace {
constexpr double kE2 = constants::kWgs84_Flattening * (2 - constants::kWgs84_Flattening);   // e^2
}  // namespace

Vec3 SitePosition_E(const GroundSite& site) {
  const double phi = site.latitude_deg * constants::kDeg, lam = site.longitude_deg * constants::kDeg;
  const double n = constants::kWgs84_Re / std::sqrt(1 - kE2 * std::sin(phi) * std::sin(phi));   // prime vertical
  return {(n + site.height_m) * std::cos(phi) * std::cos(lam), (n + site.height_m) * std::cos(phi) * std::sin(lam),
          (n * (1 - kE2) + site.height_m) * std::sin(phi)};
}

astro::Mat3 HorizonToEarthFixed(const GroundSite& site) {
  const double phi = site.latitude_deg * constants::kDeg, lam = site.longitude_deg * constants::kDeg;
  astro::Mat3 R_EH;
  R_EH.col(0) = Vec3(-std::sin(lam), std::cos(lam), 0);                                              // east
  R_EH.col(1) = Vec3(-std::sin(phi) * std::cos(lam), -std::sin(phi) * std::sin(lam), std::cos(phi));   // north
  R_EH.col(2) = Vec3(std::cos(phi) * std::cos(lam), std::cos(phi) * std::sin(lam), std::sin(phi));      // up
  return R_EH;
}

LookAngles LookAnglesOf(const GroundSite& site, double gmst, const Vec3& p_NB_N) {
  const Vec3 p_EB_E = astro::EarthFixedAttitude(gmst).conjugate() * p_NB_N;
  const Vec3 p_TB_H = HorizonToEarthFixed(site).transpose() * (p_EB_E - SitePosition_E(site));
  LookAngles a;
  a.range = p_TB_H.norm();
  a.elevation = std::asin(std::clamp(p_TB_H.z() / a.range, -1.0, 1.0));
  a.azimuth = std::atan2(p_TB_H.x(), p_TB_H.y());
  if (a.azimuth < 0) a.azimuth += 2 * constants::kPi;
  return a;
}

Vec3 InterpolatePosition(const std::vector<TrajectorySample>& s, double t) {
  if (s.empty() || t < s.front().t || t > s.back().t) {
    throw std::out_of_range("InterpolatePosition: t = " + std::to_string(t) + " s is outside the samples");
  }
  auto hi = std::lower_bound(s.begin(), s.end(), t, [](const TrajectorySample& a, double x) { return a.t < x; });
  if (hi == s.begin()) return s.front().p_NB_N;
  const TrajectorySample& b = *hi;
  const TrajectorySample& a = *(hi - 1);
  const double h = b.t - a.t, u = (t - a.t) / h;
  const double h00 = (1 + 2 * u) * (1 - u) * (1 - u), h10 = u * (1 - u) * (1 - u), h01 = u * u * (3 - 2 * u),
               h11 = u * u * (u - 1);
  return h00 * a.p_NB_N + h10 * h * a.v_NB_N + h01 * b.p_NB_N + h11 * h * b.v_NB_N;
}

std::vector<VisibilityWindow> FindVisibilityWindows(const GroundSite& site, const astro::Epoch& epoch,
                                                    const std::vector<TrajectorySample>& samples, double tolerance) {
  std::vector<VisibilityWindow> out;
  if (samples.empty()) return out;
  for (size_t i = 1; i < samples.size(); ++i) {
    if (!(samples[i].t > samples[i - 1].t)) throw std::invalid_argument("FindVisibilityWindows: sample times must increase");
  }
  const double mask = site.elevation_mask_deg * constants::kDeg;
  auto elevation = [&](double t) {
    const int64_t t_ns = static_cast<int64_t>(std::llround(t * 1e9));
    return LookAnglesOf(site, epoch.Gmst(t_ns), InterpolatePosition(samples, t)).elevation;
  };
  // Evaluation points: every sample and the midpoint of every interval.
  std::vector<double> ts;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (i > 0) ts.push_back(0.5 * (samples[i - 1].t + samples[i].t));
    ts.push_back(samples[i].t);
  }
  auto crossing = [&](double lo, double hi, bool rising) {   // elevation - mask changes sign in [lo, hi]
    while (hi - lo > tolerance) {
      const double mid = 0.5 * (lo + hi);
      const bool above = elevation(mid) >= mask;
      ((above == rising) ? hi : lo) = mid;
    }
    return rising ? hi : lo;   // the end that is in view
  };
  // The highest elevation of a window: golden-section search around its best evaluation point (a pass's
  // elevation has one maximum), to `tolerance`.
  size_t best = 0;
  auto refine_max = [&](VisibilityWindow& w) {
    double lo = std::max(w.aos, best > 0 ? ts[best - 1] : ts[best]);
    double hi = std::min(w.los, best + 1 < ts.size() ? ts[best + 1] : ts[best]);
    const double g = 0.5 * (std::sqrt(5.0) - 1);
    double a = hi - g * (hi - lo), b = lo + g * (hi - lo), fa = elevation(a), fb = elevation(b);
    while (hi - lo > tolerance) {
      if (fa < fb) {
        lo = a, a = b, fa = fb, b = lo + g * (hi - lo), fb = elevation(b);
      } else {
        hi = b, b = a, fb = fa, a = hi - g * (hi - lo), fa = elevation(a);
      }
    }
    w.max_elevation = std::max({w.max_elevation, fa, fb});
  };
  double prev_t = ts[0];
  bool in_view = elevation(ts[0]) >= mask;
  VisibilityWindow w;
  if (in_view) w = {ts[0], ts[0], elevation(ts[0]), true, false};
  for (size_t k = 1; k < ts.size(); ++k) {
    const double t = ts[k], el = elevation(t);
    const bool above = el >= mask;
    if (above && !in_view) {
      w = {crossing(prev_t, t, true), 0, el, false, false};
      best = k;
    } else if (!above && in_view) {
      w.los = crossing(prev_t, t, false);
      refine_max(w);
      out.push_back(w);
    }
    if (above && el > w.max_elevation) {
      w.max_elevation = el;
      best = k;
    }
    in_view = above;
    prev_t = t;
  }
  if (in_view) {
    w.los = ts.back();
    w.ends_in_view = true;
    refine_max(w);
    out.push_back(w);
  }
  return out;
}

std::vector<ScheduledContact> ScheduleContacts(std::vector<SpacecraftVisibility> fleet, double t0, double t1,
                                               const ScheduleRule& rule) {
  if (!(rule.min_contact > 0) || !(rule.max_contact >= rule.min_contact) || !(rule.changeover >= 0)) {
    throw std::invalid_argument("ScheduleContacts: need 0 < min_contact <= max_contact and changeover >= 0");
  }
  // The window of spacecraft k that holds t with at least min_contact left (nullptr: none).
  auto servable = [&](const SpacecraftVisibility& v, double t) -> const VisibilityWindow* {
    for (const auto& w : v.windows) {
      if (w.aos <= t && t < w.los && std::min(w.los, t1) - t >= rule.min_contact) return &w;
    }
    return nullptr;
  };
  std::vector<ScheduledContact> out;
  double t = t0;
  while (t < t1) {
    int best = -1;
    for (size_t k = 0; k < fleet.size(); ++k) {
      if (!servable(fleet[k], t)) continue;
      if (best < 0 || fleet[k].last_contact_end < fleet[best].last_contact_end ||
          (fleet[k].last_contact_end == fleet[best].last_contact_end && fleet[k].spacecraft_id < fleet[best].spacecraft_id)) {
        best = static_cast<int>(k);
      }
    }
    if (best < 0) {   // nobody now: the next window that is long enough
      double next = t1;
      for (const auto& v : fleet) {
        for (const auto& w : v.windows) {
          if (w.aos > t && std::min(w.los, t1) - w.aos >= rule.min_contact) next = std::min(next, w.aos);
        }
      }
      t = next;
      continue;
    }
    const double los = std::min(servable(fleet[best], t)->los, t1);
    auto another_waits = [&](double at) {
      for (size_t k = 0; k < fleet.size(); ++k) {
        if (static_cast<int>(k) != best && servable(fleet[k], at + rule.changeover)) return true;
      }
      return false;
    };
    double end = std::min(los, t + rule.max_contact);
    while (end < los && !another_waits(end)) end = std::min(los, end + rule.max_contact);
    out.push_back({fleet[best].spacecraft_id, t, end});
    fleet[best].last_contact_end = end;
    t = end + rule.changeover;
  }
  for (size_t i = 1; i < out.size(); ++i) {
    if (out[i].start < out[i - 1].end) throw std::logic_error("ScheduleContacts: two contacts overlap");
  }
  return out;
}

}  // namespace satsim::ground
