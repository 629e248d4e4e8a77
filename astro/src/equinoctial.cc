#include "satsim/astro/equinoctial.h"

#include <cmath>
#include <stdexcept>

#include "satsim/astro/constants.h"

namespace satsim::astro {

EquinoctialElements CartesianToEquinoctial(const Vec3& r, const Vec3& v, double mu) {
  const Vec3 hv = r.cross(v);
  const double hn = hv.norm();
  const Vec3 w = hv / hn;   // orbit normal
  if (w.z() <= -1 + 1e-12) throw std::invalid_argument("CartesianToEquinoctial: a retrograde equatorial orbit (i = 180 deg)");
  EquinoctialElements e;
  e.p = hn * hn / mu;
  e.h = -w.y() / (1 + w.z());
  e.k = w.x() / (1 + w.z());
  // The equinoctial frame: f_hat, g_hat in the orbit plane.
  const double s2 = 1 + e.h * e.h + e.k * e.k;
  const Vec3 fh = Vec3(1 + e.h * e.h - e.k * e.k, 2 * e.h * e.k, -2 * e.k) / s2;
  const Vec3 gh = Vec3(2 * e.h * e.k, 1 - e.h * e.h + e.k * e.k, 2 * e.h) / s2;
  const Vec3 ecc = v.cross(hv) / mu - r / r.norm();
  e.f = ecc.dot(fh);
  e.g = ecc.dot(gh);
  e.L = std::atan2(r.dot(gh), r.dot(fh));
  return e;
}

void EquinoctialToCartesian(const EquinoctialElements& e, double mu, Vec3* r, Vec3* v) {
  const double cL = std::cos(e.L), sL = std::sin(e.L);
  const double s2 = 1 + e.h * e.h + e.k * e.k, a2 = e.h * e.h - e.k * e.k;
  const double w = 1 + e.f * cL + e.g * sL, rn = e.p / w, sq = std::sqrt(mu / e.p);
  *r = rn / s2 * Vec3(cL + a2 * cL + 2 * e.h * e.k * sL, sL - a2 * sL + 2 * e.h * e.k * cL, 2 * (e.h * sL - e.k * cL));
  *v = -sq / s2 *
       Vec3(sL + a2 * sL - 2 * e.h * e.k * cL + e.g - 2 * e.f * e.h * e.k + a2 * e.g,
            -cL + a2 * cL + 2 * e.h * e.k * sL - e.f + 2 * e.g * e.h * e.k + a2 * e.f,
            -2 * (e.h * cL + e.k * sL + e.f * e.h + e.g * e.k));
}

namespace {

OdeSolver::Options Options(double rel_tol) {
  OdeSolver::Options o;
  o.rel_tol = rel_tol;
  o.abs_tol = {rel_tol * 1e3, rel_tol, rel_tol, rel_tol, rel_tol, rel_tol * 1e3, 1e-9};   // p [m], f, g, h, k, time [s], mass
  return o;
}

}  // namespace

EquinoctialPropagator::EquinoctialPropagator(const OrbitForces& forces, const Epoch& epoch, const OrbitState& initial,
                                             double rel_tol, double t0)
    : forces_(forces),
      ephemeris_(epoch),
      solver_(7, [this](double L, const double* y, double* yd) { Rhs(L, y, yd); }, Options(rel_tol)) {
  if (forces.zonal_degree < 0 || forces.zonal_degree > 6) throw std::invalid_argument("EquinoctialPropagator: zonal_degree must be 0..6");
  if (!(initial.mass > 0)) throw std::invalid_argument("EquinoctialPropagator: mass must be positive");
  const EquinoctialElements e = CartesianToEquinoctial(initial.p_NB_N, initial.v_NB_N, constants::kEgm96_Mu);
  const double e2 = e.f * e.f + e.g * e.g;
  if (!(e2 < 1)) throw std::invalid_argument("EquinoctialPropagator: the orbit is not elliptic (e >= 1)");
  const double a = e.p / (1 - e2);
  n0_ = std::sqrt(constants::kEgm96_Mu / (a * a * a));   // the mean motion at the start
  t0_ = t0;
  L0_ = e.L;
  t_ = t0;
  const double y[7] = {e.p, e.f, e.g, e.h, e.k, 0.0, initial.mass};   // y[5] = t - t0 - (L - L0) / n0
  std::copy(y, y + 7, y_);
  solver_.SetRoots(1, [this](double L, const double* y, double* g) { g[0] = TimeOf(L, y) - target_t_; }, {+1});
  solver_.Reset(e.L, y_);
}

double EquinoctialPropagator::TimeOf(double L, const double* y) const { return t0_ + (L - L0_) / n0_ + y[5]; }

void EquinoctialPropagator::SetThrust(const Vec3& F, double mass_flow) {
  F_thrust_N_ = F;
  mass_flow_ = mass_flow;
}

void EquinoctialPropagator::PropagateTo(double t) {
  if (!(t > t_)) return;
  // The independent variable is L: integrate until the time, a state, reaches t (a root), restarting at the
  // current point (a new target, and a thrust that may have changed).
  target_t_ = t;
  double L = solver_.time();
  solver_.Reset(L, y_);
  for (;;) {
    const double L_out = L + 2 * M_PI;   // at most a revolution per call: the root falls in one
    const std::vector<int> roots = solver_.AdvanceUntilRoot(L_out, y_);
    L = solver_.time();
    if (!roots.empty()) break;
  }
  t_ = t;
}

OrbitState EquinoctialPropagator::state() const {
  OrbitState s;
  EquinoctialToCartesian({y_[0], y_[1], y_[2], y_[3], y_[4], solver_.time()}, constants::kEgm96_Mu, &s.p_NB_N, &s.v_NB_N);
  s.mass = y_[6];
  return s;
}

// The Gauss variational equations in modified equinoctial elements with the perturbing acceleration
// (everything but the central body's point mass) in the radial, transverse, normal frame; divided by dL/dt,
// as L is the independent variable (steps even in angle: a perigee of an eccentric orbit takes no smaller
// steps in L than its apogee).
void EquinoctialPropagator::Rhs(double L, const double* y, double* yd) const {
  const double mu = constants::kEgm96_Mu;
  const EquinoctialElements e{y[0], y[1], y[2], y[3], y[4], L};
  const double t = TimeOf(L, y), mass = y[6];
  Vec3 r, v;
  EquinoctialToCartesian(e, mu, &r, &v);
  const double rn = r.norm();
  Vec3 a = ForceModelAcceleration(forces_, ephemeris_, t, r, v, mass) + mu / (rn * rn * rn) * r;
  if (mass > 0) a += F_thrust_N_ / mass;
  const Vec3 ir = r / rn, in = r.cross(v).normalized(), it = in.cross(ir);
  const double ar = a.dot(ir), at = a.dot(it), an = a.dot(in);
  const double cL = std::cos(L), sL = std::sin(L);
  const double w = 1 + e.f * cL + e.g * sL, s2 = 1 + e.h * e.h + e.k * e.k, q = std::sqrt(e.p / mu);
  const double hk = e.h * sL - e.k * cL;
  const double L_dot = std::sqrt(mu * e.p) * (w / e.p) * (w / e.p) + q * hk * an / w;
  const double dt_dL = 1 / L_dot;
  yd[0] = 2 * e.p / w * q * at * dt_dL;
  yd[1] = q * (ar * sL + ((w + 1) * cL + e.f) * at / w - hk * e.g * an / w) * dt_dL;
  yd[2] = q * (-ar * cL + ((w + 1) * sL + e.g) * at / w + hk * e.f * an / w) * dt_dL;
  yd[3] = q * s2 * an * cL / (2 * w) * dt_dL;
  yd[4] = q * s2 * an * sL / (2 * w) * dt_dL;
  yd[5] = dt_dL - 1 / n0_;
  yd[6] = -mass_flow_ * dt_dL;
}

}  // namespace satsim::astro
