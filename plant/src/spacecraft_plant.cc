#include "satsim/plant/spacecraft_plant.h"

#include <cmath>
#include <stdexcept>

#include "satsim/astro/constants.h"
#include "satsim/astro/ephemeris.h"
#include "satsim/astro/igrf.h"

namespace satsim::plant {
namespace {
constexpr int kP = 0, kV = 3, kM = 6, kQ = 7, kW = 11, kG = 14, kA = 15;   // offsets in y
int64_t ToNs(double t) { return static_cast<int64_t>(std::llround(t * 1e9)); }
}  // namespace

SpacecraftPlant::SpacecraftPlant(const SpacecraftPlantConfig& config, const Epoch& epoch,
                                 const SpacecraftState& initial)
    : config_(config),
      epoch_(epoch),
      ephemeris_(epoch),
      solver_(kA + static_cast<int>(config.cmgs.C_BG.size()),
              [this](double t, const double* y, double* yd) { Rhs(t, y, yd); },
              [&] {
                OdeSolver::Options o;
                o.rel_tol = config.rel_tol;
                const int n = kA + static_cast<int>(config.cmgs.C_BG.size());
                o.abs_tol.assign(n, config.abs_tol_attitude);
                for (int i = 0; i < 3; ++i) {
                  o.abs_tol[kP + i] = config.abs_tol_position;
                  o.abs_tol[kV + i] = config.abs_tol_velocity;
                  o.abs_tol[kW + i] = config.abs_tol_rate;
                }
                o.abs_tol[kM] = 1e-9;
                return o;
              }()),
      state_(initial) {
  if (static_cast<int>(initial.gimbal_angle.size()) != n_cmg()) {
    throw std::invalid_argument("SpacecraftPlant: one initial gimbal angle per CMG");
  }
  if (!(initial.mass > 0)) throw std::invalid_argument("SpacecraftPlant: mass must be positive");
  state_.q_NB.normalize();
  solver_.SetRoots(
      2,
      [this](double t, const double* y, double* g) {
        const Vec3 p(y[kP], y[kP + 1], y[kP + 2]);
        g[0] = p.z();
        g[1] = ShadowBoundary(p, ephemeris_.Sun(t), config_.orbit.shadow);
      },
      {+1, 0});
  std::vector<double> y(solver_.size());
  Pack(state_, y.data());
  solver_.Reset(0.0, y.data());
}

std::vector<OrbitEventRecord> SpacecraftPlant::TakeEvents() {
  std::vector<OrbitEventRecord> out;
  out.swap(events_);
  return out;
}

Mat3 SpacecraftPlant::Inertia(double g) const {
  Mat3 J = config_.J0_B;
  if (config_.panels.present) {
    const PanelConfig& p = config_.panels;
    const double c = std::cos(g), s = std::sin(g), Jd = p.Jx - p.Jy;
    Mat3 Jp;
    Jp << p.Jx * c * c + p.Jy * s * s, Jd * c * s, 0, Jd * c * s, p.Jx * s * s + p.Jy * c * c, 0, 0, 0, p.Jz;
    J += 2.0 * Jp;
  }
  return J;
}

Vec3 SpacecraftPlant::CmgMomentumB(const std::vector<double>& alpha) const {
  Vec3 H = Vec3::Zero();
  for (int i = 0; i < n_cmg(); ++i) H += config_.cmgs.C_BG[i] * Vec3(0, std::cos(alpha[i]), std::sin(alpha[i]));
  return config_.cmgs.h0 * H;
}

Vec3 SpacecraftPlant::PanelTorque(double g, double g_dot, double g_ddot, const Vec3& w) const {
  if (!config_.panels.present) return Vec3::Zero();
  const double Jd = config_.panels.Jx - config_.panels.Jy, s2 = std::sin(2 * g), c2 = std::cos(2 * g);
  return Vec3(2 * g_dot * Jd * (s2 * w.x() - c2 * w.y()), -2 * g_dot * Jd * (c2 * w.x() + s2 * w.y()),
              -2 * config_.panels.Jz * g_ddot);
}

void SpacecraftPlant::Pack(const SpacecraftState& s, double* y) const {
  for (int i = 0; i < 3; ++i) { y[kP + i] = s.p_NB_N[i]; y[kV + i] = s.v_NB_N[i]; y[kW + i] = s.w_NB_B[i]; }
  y[kM] = s.mass;
  QuatToArray(s.q_NB, y + kQ);
  y[kG] = s.panel_angle;
  for (int i = 0; i < n_cmg(); ++i) y[kA + i] = s.gimbal_angle[i];
}

SpacecraftState SpacecraftPlant::Unpack(const double* y) const {
  SpacecraftState s;
  s.p_NB_N = Vec3(y[kP], y[kP + 1], y[kP + 2]);
  s.v_NB_N = Vec3(y[kV], y[kV + 1], y[kV + 2]);
  s.mass = y[kM];
  s.q_NB = QuatFromArray(y + kQ);
  s.w_NB_B = Vec3(y[kW], y[kW + 1], y[kW + 2]);
  s.panel_angle = y[kG];
  s.gimbal_angle.assign(y + kA, y + kA + n_cmg());
  return s;
}

void SpacecraftPlant::Rhs(double t, const double* y, double* yd) const {
  const Vec3 p(y[kP], y[kP + 1], y[kP + 2]);
  const Vec3 v(y[kV], y[kV + 1], y[kV + 2]);
  const double mass = y[kM];
  const Quat q = QuatFromArray(y + kQ).normalized();
  const Vec3 w(y[kW], y[kW + 1], y[kW + 2]);
  const double gamma = y[kG];
  const int64_t t_ns = ToNs(t);

  // Translation.
  Vec3 a = ForceModelAcceleration(config_.orbit, ephemeris_, t, p, v, mass);
  a += q * inputs_.thrust_B / mass;
  for (int i = 0; i < 3; ++i) { yd[kP + i] = v[i]; yd[kV + i] = a[i]; }
  yd[kM] = -inputs_.mass_flow;

  // Rotation.
  yd[kG] = inputs_.panel_rate;
  for (int i = 0; i < n_cmg(); ++i) yd[kA + i] = inputs_.gimbal_rate.empty() ? 0.0 : inputs_.gimbal_rate[i];
  if (config_.ideal_attitude) {
    for (int i = 0; i < 4; ++i) yd[kQ + i] = 0.0;
    for (int i = 0; i < 3; ++i) yd[kW + i] = 0.0;
    return;
  }
  const Mat3 J = Inertia(gamma);
  std::vector<double> alpha(y + kA, y + kA + n_cmg());
  Vec3 K = J * w + CmgMomentumB(alpha);
  if (config_.panels.present) K += Vec3(0, 0, 2 * config_.panels.Jz * inputs_.panel_rate);
  Vec3 tau = Vec3::Zero();
  const double r = p.norm();
  if (config_.gravity_gradient) {
    const Vec3 o2 = q.conjugate() * (p / r);
    tau += 3 * constants::kEgm96_Mu / (r * r * r) * o2.cross(J * o2);
  }
  if (config_.magnetic_torque && inputs_.m_B.squaredNorm() > 0) {
    tau += inputs_.m_B.cross(q.conjugate() * FieldAt(p, t_ns));
  }
  tau += inputs_.p_thrust_B.cross(inputs_.thrust_B);
  Vec3 H_dot = Vec3::Zero();
  for (int i = 0; i < n_cmg(); ++i) {
    const double u = inputs_.gimbal_rate.empty() ? 0.0 : inputs_.gimbal_rate[i];
    H_dot += config_.cmgs.h0 * u * (config_.cmgs.C_BG[i] * Vec3(0, -std::sin(alpha[i]), std::cos(alpha[i])));
  }
  const Vec3 rhs = tau - w.cross(K) + PanelTorque(gamma, inputs_.panel_rate, 0.0, w) - H_dot;
  const Vec3 w_dot = J.ldlt().solve(rhs);
  const Eigen::Vector4d q_dot = QuatDerivative(QuatFromArray(y + kQ), w);
  for (int i = 0; i < 4; ++i) yd[kQ + i] = q_dot[i];
  for (int i = 0; i < 3; ++i) yd[kW + i] = w_dot[i];
}

void SpacecraftPlant::AdvanceTo(int64_t t_ns, const SpacecraftInputs& in) {
  if (t_ns < t_ns_) throw std::invalid_argument("SpacecraftPlant::AdvanceTo: time goes backwards");
  if (!in.gimbal_rate.empty() && static_cast<int>(in.gimbal_rate.size()) != n_cmg()) {
    throw std::invalid_argument("SpacecraftPlant: one gimbal rate per CMG");
  }
  if (t_ns == t_ns_) return;
  // (From the present state: two steps nanoseconds apart can be one time in seconds, and then the solver
  // does not move: the state stays what it was.)
  std::vector<double> y(solver_.size());
  Pack(state_, y.data());
  const bool changed = !have_inputs_ || in.m_B != inputs_.m_B || in.panel_rate != inputs_.panel_rate ||
                       in.gimbal_rate != inputs_.gimbal_rate || in.thrust_B != inputs_.thrust_B ||
                       in.p_thrust_B != inputs_.p_thrust_B || in.mass_flow != inputs_.mass_flow ||
                       (config_.ideal_attitude && (in.q_NB_cmd.coeffs() != inputs_.q_NB_cmd.coeffs() ||
                                                   in.w_NB_B_cmd != inputs_.w_NB_B_cmd));
  // (Ideal attitude: a new command is taken at once; an unchanged one is not taken again. Resetting the
  // integrator at every step made the truth depend on the step grid: in a fleet another spacecraft's
  // steps changed this one's orbit in the last bits.)
  if (changed) {
    // A new panel rate is an impulsive panel acceleration: the body takes up the momentum change.
    if (config_.panels.present && !config_.ideal_attitude) {
      const double d_rate = in.panel_rate - (have_inputs_ ? inputs_.panel_rate : 0.0);
      state_.w_NB_B -= Inertia(state_.panel_angle).ldlt().solve(Vec3(0, 0, 2 * config_.panels.Jz * d_rate));
    }
    if (config_.ideal_attitude) {
      state_.q_NB = in.q_NB_cmd.normalized();
      state_.w_NB_B = in.w_NB_B_cmd;
    }
    inputs_ = in;
    have_inputs_ = true;
    Pack(state_, y.data());
    solver_.Reset(static_cast<double>(t_ns_) * 1e-9, y.data());
  }
  const double t_out = static_cast<double>(t_ns) * 1e-9;
  while (solver_.time() < t_out) {
    const std::vector<int> roots = solver_.AdvanceUntilRoot(t_out, y.data());
    if (roots.empty()) continue;
    const SpacecraftState at = Unpack(y.data());
    for (int r : roots) {
      OrbitEventRecord e{OrbitEventKind::kAscendingNode, solver_.time(), {at.p_NB_N, at.v_NB_N, at.mass}};
      if (r == 1) {
        const Vec3 sun = ephemeris_.Sun(solver_.time());
        const double later = ShadowBoundary(at.p_NB_N + at.v_NB_N, sun, config_.orbit.shadow);
        e.kind = later < ShadowBoundary(at.p_NB_N, sun, config_.orbit.shadow) ? OrbitEventKind::kEclipseEntry
                                                                               : OrbitEventKind::kEclipseExit;
      }
      events_.push_back(e);
    }
  }
  t_ns_ = t_ns;
  state_ = Unpack(y.data());
  const double qn = state_.q_NB.norm();
  if (std::abs(qn - 1.0) > 1e-10) {
    state_.q_NB.coeffs() /= qn;
    Pack(state_, y.data());
    solver_.SetState(y.data());
  }
}

Vec3 SpacecraftPlant::AngularMomentumN() const {
  Vec3 K = Inertia(state_.panel_angle) * state_.w_NB_B + CmgMomentumB(state_.gimbal_angle);
  if (config_.panels.present && have_inputs_) K += Vec3(0, 0, 2 * config_.panels.Jz * inputs_.panel_rate);
  return state_.q_NB * K;
}

double SpacecraftPlant::RotationalEnergy() const {
  return 0.5 * state_.w_NB_B.dot(Inertia(state_.panel_angle) * state_.w_NB_B);
}

Vec3 SpacecraftPlant::GravityGradientTorqueB() const {
  const double r = state_.p_NB_N.norm();
  const Vec3 o2 = state_.q_NB.conjugate() * (state_.p_NB_N / r);
  return 3 * constants::kEgm96_Mu / (r * r * r) * o2.cross(Inertia(state_.panel_angle) * o2);
}

Vec3 SpacecraftPlant::FieldAt(const Vec3& p_N, int64_t t_ns) const {
  const double gmst = epoch_.Gmst(t_ns);
  if (config_.field == MagneticFieldModel::kTiltedDipole) return field_.FieldN(p_N, gmst);
  const Quat q_NE = EarthFixedAttitude(gmst);
  return q_NE * Igrf13::Default().FieldE(q_NE.conjugate() * p_N, DecimalYear(epoch_.DaysSinceJ2000Utc(t_ns)));
}

Vec3 SpacecraftPlant::FieldN() const { return FieldAt(state_.p_NB_N, t_ns_); }

Vec3 SpacecraftPlant::SunN() const { return ephemeris_.Sun(static_cast<double>(t_ns_) * 1e-9); }

double SpacecraftPlant::SunlitFraction() const {
  return astro::SunlitFraction(state_.p_NB_N, SunN(), config_.orbit.shadow);
}

}  // namespace satsim::plant
