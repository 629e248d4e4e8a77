#include "satsim/plant/rigid_body_plant.h"

#include <cmath>
#include <stdexcept>

#include "satsim/plant/constants.h"

namespace satsim::plant {
namespace {

OdeSolver::Options SolverOptions(const RigidBodyPlantConfig& c) {
  OdeSolver::Options o;
  o.rel_tol = c.rel_tol;
  o.abs_tol = {c.abs_tol_position, c.abs_tol_position, c.abs_tol_position, c.abs_tol_velocity, c.abs_tol_velocity,
               c.abs_tol_velocity, c.abs_tol_attitude, c.abs_tol_attitude, c.abs_tol_attitude, c.abs_tol_attitude,
               c.abs_tol_rate, c.abs_tol_rate, c.abs_tol_rate};
  return o;
}

void Pack(const RigidBodyState& s, double* y) {
  for (int i = 0; i < 3; ++i) { y[i] = s.p_NB_N[i]; y[3 + i] = s.v_NB_N[i]; y[10 + i] = s.w_NB_B[i]; }
  QuatToArray(s.q_NB, y + 6);
}

RigidBodyState Unpack(const double* y) {
  RigidBodyState s;
  s.p_NB_N = Vec3(y[0], y[1], y[2]);
  s.v_NB_N = Vec3(y[3], y[4], y[5]);
  s.q_NB = QuatFromArray(y + 6);
  s.w_NB_B = Vec3(y[10], y[11], y[12]);
  return s;
}

Vec3 J2Acceleration(const Vec3& p, double mu) {
  using namespace constants;
  const double r2 = p.squaredNorm();
  const double r = std::sqrt(r2);
  const double k = 1.5 * kEgm96_J2 * mu * kEgm96_Re * kEgm96_Re / (r2 * r2 * r);
  const double zr2 = 5.0 * p.z() * p.z() / r2;
  return Vec3(k * p.x() * (zr2 - 1.0), k * p.y() * (zr2 - 1.0), k * p.z() * (zr2 - 3.0));
}

}  // namespace

RigidBodyPlant::RigidBodyPlant(const RigidBodyPlantConfig& config, const Epoch& epoch, const RigidBodyState& initial)
    : config_(config),
      epoch_(epoch),
      J_inv_B_(config.J_B.inverse()),
      solver_(kN, [this](double t, const double* y, double* y_dot) { Rhs(t, y, y_dot); }, SolverOptions(config)),
      state_(initial) {
  if (!(config.mu > 0)) throw std::invalid_argument("RigidBodyPlant: mu must be positive");
  state_.q_NB.normalize();
  double y[kN];
  Pack(state_, y);
  solver_.Reset(0.0, y);
}

void RigidBodyPlant::Rhs(double t, const double* y, double* y_dot) const {
  const Vec3 p(y[0], y[1], y[2]);
  const Quat q = QuatFromArray(y + 6);
  const Vec3 w(y[10], y[11], y[12]);
  const double r = p.norm();
  Vec3 a = -config_.mu / (r * r * r) * p;
  if (config_.j2) a += J2Acceleration(p, config_.mu);
  // The quaternion inside a step is not exactly unit: rotate with the normalized one.
  const Quat q_unit = q.normalized();
  Vec3 torque_B = Vec3::Zero();
  if (config_.gravity_gradient) {
    const Vec3 o2_B = q_unit.conjugate() * (p / r);
    torque_B += 3.0 * config_.mu / (r * r * r) * o2_B.cross(config_.J_B * o2_B);
  }
  if (config_.magnetic_torque && m_B_.squaredNorm() > 0.0) {
    const int64_t t_ns = static_cast<int64_t>(std::llround(t * 1e9));
    const Vec3 b_B = q_unit.conjugate() * field_.FieldN(p, epoch_.Gmst(t_ns));
    torque_B += m_B_.cross(b_B);
  }
  const Vec3 w_dot = J_inv_B_ * (torque_B - w.cross(config_.J_B * w));
  const Eigen::Vector4d q_dot = QuatDerivative(q, w);
  for (int i = 0; i < 3; ++i) { y_dot[i] = y[3 + i]; y_dot[3 + i] = a[i]; y_dot[10 + i] = w_dot[i]; }
  for (int i = 0; i < 4; ++i) y_dot[6 + i] = q_dot[i];
}

void RigidBodyPlant::AdvanceTo(int64_t t_ns, const Vec3& m_B) {
  if (t_ns < t_ns_) throw std::invalid_argument("RigidBodyPlant::AdvanceTo: time goes backwards");
  if (t_ns == t_ns_) return;
  double y[kN];
  if (m_B != m_B_) {
    // A new held input is a discontinuity of the right-hand side: restart the method there.
    m_B_ = m_B;
    Pack(state_, y);
    solver_.Reset(static_cast<double>(t_ns_) * 1e-9, y);
  }
  solver_.Advance(static_cast<double>(t_ns) * 1e-9, y);
  t_ns_ = t_ns;
  state_ = Unpack(y);
  const double qn = state_.q_NB.norm();
  // Renormalize (a restart of the method) only when the drift of |q| is no longer negligible.
  if (std::abs(qn - 1.0) > 1e-10) {
    state_.q_NB.coeffs() /= qn;
    Pack(state_, y);
    solver_.SetState(y);
  }
}

RigidBodyEnvironment RigidBodyPlant::EnvironmentNow() const {
  RigidBodyEnvironment env;
  env.gmst = epoch_.Gmst(t_ns_);
  env.b_N = field_.FieldN(state_.p_NB_N, env.gmst);
  env.b_B = state_.q_NB.conjugate() * env.b_N;
  const double r = state_.p_NB_N.norm();
  const Vec3 o2_B = state_.q_NB.conjugate() * (state_.p_NB_N / r);
  env.torque_gg_B = 3.0 * config_.mu / (r * r * r) * o2_B.cross(config_.J_B * o2_B);
  return env;
}

Vec3 RigidBodyPlant::AngularMomentumN() const { return state_.q_NB * (config_.J_B * state_.w_NB_B); }

double RigidBodyPlant::RotationalEnergy() const { return 0.5 * state_.w_NB_B.dot(config_.J_B * state_.w_NB_B); }

}  // namespace satsim::plant
