#include "satsim/astro/orbit_propagator.h"

#include <cmath>
#include <stdexcept>

#include "satsim/astro/constants.h"
#include "satsim/astro/ephemeris.h"
#include "satsim/astro/gravity.h"

namespace satsim::astro {
namespace {

OdeSolver::Options Options(const OrbitIntegratorTolerances& t) {
  OdeSolver::Options o;
  o.rel_tol = t.rel_tol;
  o.abs_tol = {t.abs_tol_position, t.abs_tol_position, t.abs_tol_position, t.abs_tol_velocity,
               t.abs_tol_velocity, t.abs_tol_velocity, 1e-9};
  return o;
}


}  // namespace

OrbitPropagator::OrbitPropagator(const OrbitForces& forces, const Epoch& epoch, const OrbitState& initial,
                                 const OrbitIntegratorTolerances& tolerances, double t0, bool find_events)
    : forces_(forces),
      epoch_(epoch),
      ephemeris_(epoch),
      solver_(7, [this](double t, const double* y, double* yd) { Rhs(t, y, yd); }, Options(tolerances)),
      state_(initial) {
  if (forces.zonal_degree < 0 || forces.zonal_degree > 6) {
    throw std::invalid_argument("OrbitPropagator: zonal_degree must be 0..6");
  }
  if (!(initial.mass > 0)) throw std::invalid_argument("OrbitPropagator: mass must be positive");
  if (find_events) solver_.SetRoots(2, [this](double t, const double* y, double* g) { Events(t, y, g); }, {+1, 0});
  const double y[7] = {initial.p_NB_N.x(), initial.p_NB_N.y(), initial.p_NB_N.z(), initial.v_NB_N.x(),
                       initial.v_NB_N.y(), initial.v_NB_N.z(), initial.mass};
  solver_.Reset(t0, y);
}

Vec3 ForceModelAcceleration(const OrbitForces& f, EphemerisCache& ephemeris, double t, const Vec3& p, const Vec3& v,
                            double mass) {
  Vec3 a = ZonalGravity(p, constants::kEgm96_Mu, f.zonal_degree);
  Vec3 sun = Vec3::Zero();
  if (f.sun || f.srp) sun = ephemeris.Sun(t);
  if (f.sun) a += ThirdBodyAcceleration(p, sun, constants::kDe405_MuSun);
  if (f.moon) a += ThirdBodyAcceleration(p, ephemeris.Moon(t), constants::kDe405_MuMoon);
  if (f.drag) {
    const Vec3 v_rel = v - Vec3(0, 0, constants::kIers2010_EarthRate).cross(p);
    const double rho = ExponentialDensity(p.norm() - constants::kWgs84_Re);
    a += -0.5 * rho * f.drag_coefficient * f.drag_area / mass * v_rel.norm() * v_rel;
  }
  if (f.srp) {
    const Vec3 to_sun = sun - p;
    const double d = to_sun.norm();
    const double k = constants::kIau2012_AstronomicalUnit / d;
    a += -SunlitFraction(p, sun, f.shadow) * constants::kIers2010_SolarPressure1Au * f.reflectivity * f.srp_area /
         mass * k * k * (to_sun / d);
  }
  return a;
}

void OrbitPropagator::Rhs(double t, const double* y, double* yd) const {
  const Vec3 p(y[0], y[1], y[2]);
  const Vec3 v(y[3], y[4], y[5]);
  Vec3 a = ForceModelAcceleration(forces_, ephemeris_, t, p, v, y[6]);
  if (mass_flow_ != 0.0 || F_thrust_N_.squaredNorm() > 0) a += F_thrust_N_ / y[6];
  for (int i = 0; i < 3; ++i) {
    yd[i] = y[3 + i];
    yd[3 + i] = a[i];
  }
  yd[6] = -mass_flow_;
}

void OrbitPropagator::Events(double t, const double* y, double* g) const {
  const Vec3 p(y[0], y[1], y[2]);
  g[0] = p.z();   // ascending node: rising zero
  g[1] = ShadowBoundary(p, ephemeris_.Sun(t), forces_.shadow);
}

void OrbitPropagator::SetThrust(const Vec3& F_thrust_N, double mass_flow) {
  if (!F_thrust_N.allFinite() || !(mass_flow >= 0)) throw std::invalid_argument("SetThrust: bad thrust or mass flow");
  F_thrust_N_ = F_thrust_N;
  mass_flow_ = mass_flow;
  const double y[7] = {state_.p_NB_N.x(), state_.p_NB_N.y(), state_.p_NB_N.z(), state_.v_NB_N.x(),
                       state_.v_NB_N.y(), state_.v_NB_N.z(), state_.mass};
  solver_.Reset(solver_.time(), y);
}

void OrbitPropagator::PropagateTo(double t, std::vector<OrbitEventRecord>* events) {
  double y[7];
  // Within a microsecond counts as there: CVODE refuses an output time that close (it cannot take a step).
  while (t - solver_.time() > 1e-6) {
    const std::vector<int> roots = solver_.AdvanceUntilRoot(t, y);
    state_ = {Vec3(y[0], y[1], y[2]), Vec3(y[3], y[4], y[5]), y[6]};
    if (!events) continue;
    for (int r : roots) {
      if (r == 0) {
        events->push_back({OrbitEventKind::kAscendingNode, solver_.time(), state_});
      } else {
        // Entering the shadow: the boundary function is falling. Compare with its value a moment later.
        const Vec3 s = ephemeris_.Sun(solver_.time());
        const double dt = 1.0;
        const double g_later = ShadowBoundary(state_.p_NB_N + dt * state_.v_NB_N, s, forces_.shadow);
        const double g_now = ShadowBoundary(state_.p_NB_N, s, forces_.shadow);
        events->push_back({g_later < g_now ? OrbitEventKind::kEclipseEntry : OrbitEventKind::kEclipseExit,
                           solver_.time(), state_});
      }
    }
  }
  if (state_.mass <= 0) throw std::runtime_error("OrbitPropagator: mass reached zero");
}

}  // namespace satsim::astro
