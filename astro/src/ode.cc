#include "satsim/astro/ode.h"

#include <cmath>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <stdexcept>
#include <string>

namespace satsim::astro {

struct OdeSolver::Impl {
  SUNContext ctx = nullptr;
  void* cvode = nullptr;
  N_Vector y = nullptr;
  N_Vector abs_tol = nullptr;
  SUNNonlinearSolver nls = nullptr;
  Rhs rhs;
  std::string last_error;
  Roots roots;
  int n_roots = 0;
  std::vector<int> root_directions;
  bool initialized = false;
  Options options;
  long rhs_evals_before = 0;   // evaluations from earlier (re)initializations
  long steps_before = 0;

  static int Callback(realtype t, N_Vector y, N_Vector y_dot, void* user) {
    auto* self = static_cast<Impl*>(user);
    self->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(y_dot));
    return 0;
  }
  static int RootCallback(realtype t, N_Vector y, realtype* g, void* user) {
    auto* self = static_cast<Impl*>(user);
    self->roots(t, N_VGetArrayPointer(y), g);
    return 0;
  }
};

namespace {
void Check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(std::string("CVODE ") + what + " failed with flag " + std::to_string(flag));
}
}  // namespace

OdeSolver::OdeSolver(int n, Rhs rhs, const Options& options) : impl_(std::make_unique<Impl>()), n_(n) {
  if (n <= 0) throw std::invalid_argument("OdeSolver: state size must be positive");
  if (!(options.abs_tol.size() == 1 || static_cast<int>(options.abs_tol.size()) == n)) {
    throw std::invalid_argument("OdeSolver: abs_tol must have 1 or n entries");
  }
  impl_->rhs = std::move(rhs);
  impl_->options = options;
  Check(SUNContext_Create(nullptr, &impl_->ctx), "SUNContext_Create");
  impl_->y = N_VNew_Serial(n, impl_->ctx);
  impl_->abs_tol = N_VNew_Serial(n, impl_->ctx);
  for (int i = 0; i < n; ++i) {
    NV_Ith_S(impl_->abs_tol, i) = options.abs_tol.size() == 1 ? options.abs_tol[0] : options.abs_tol[i];
  }
  impl_->cvode = CVodeCreate(CV_ADAMS, impl_->ctx);
  if (!impl_->cvode) throw std::runtime_error("CVodeCreate failed");
}

OdeSolver::~OdeSolver() {
  if (impl_->cvode) CVodeFree(&impl_->cvode);
  if (impl_->nls) SUNNonlinSolFree(impl_->nls);
  if (impl_->y) N_VDestroy(impl_->y);
  if (impl_->abs_tol) N_VDestroy(impl_->abs_tol);
  if (impl_->ctx) SUNContext_Free(&impl_->ctx);
}

void OdeSolver::Reset(double t0, const double* y0) {
  for (int i = 0; i < n_; ++i) NV_Ith_S(impl_->y, i) = y0[i];
  t_ = t0;
  if (!impl_->initialized) {
    Check(CVodeInit(impl_->cvode, &Impl::Callback, t0, impl_->y), "CVodeInit");
    Check(CVodeSVtolerances(impl_->cvode, impl_->options.rel_tol, impl_->abs_tol), "CVodeSVtolerances");
    Check(CVodeSetUserData(impl_->cvode, impl_.get()), "CVodeSetUserData");
    impl_->nls = SUNNonlinSol_FixedPoint(impl_->y, 0, impl_->ctx);
    Check(CVodeSetNonlinearSolver(impl_->cvode, impl_->nls), "CVodeSetNonlinearSolver");
    Check(CVodeSetMaxNumSteps(impl_->cvode, impl_->options.max_steps_per_advance), "CVodeSetMaxNumSteps");
    // Keep CVODE's last message for our exception (CV_TOO_MUCH_WORK returns are expected: not printed).
    CVodeSetErrHandlerFn(
        impl_->cvode,
        [](int, const char* module, const char* function, char* msg, void* user) {
          static_cast<Impl*>(user)->last_error = std::string(module) + " " + function + ": " + msg;
        },
        impl_.get());
    Check(CVodeSetMaxOrd(impl_->cvode, impl_->options.max_order), "CVodeSetMaxOrd");
    if (impl_->n_roots > 0) {
      Check(CVodeRootInit(impl_->cvode, impl_->n_roots, &Impl::RootCallback), "CVodeRootInit");
      Check(CVodeSetRootDirection(impl_->cvode, impl_->root_directions.data()), "CVodeSetRootDirection");
    }
    impl_->initialized = true;
  } else {
    long evals = 0, steps = 0;
    CVodeGetNumRhsEvals(impl_->cvode, &evals);
    CVodeGetNumSteps(impl_->cvode, &steps);
    impl_->rhs_evals_before += evals;
    impl_->steps_before += steps;
    Check(CVodeReInit(impl_->cvode, t0, impl_->y), "CVodeReInit");
  }
}

void OdeSolver::SetState(const double* y) { Reset(t_, y); }

void OdeSolver::SetRoots(int n, Roots g, const std::vector<int>& directions) {
  if (impl_->initialized) throw std::logic_error("OdeSolver::SetRoots after Reset");
  if (static_cast<int>(directions.size()) != n) throw std::invalid_argument("SetRoots: one direction per function");
  impl_->n_roots = n;
  impl_->roots = std::move(g);
  impl_->root_directions = directions;
}

std::vector<int> OdeSolver::AdvanceUntilRoot(double t_out, double* y_out) {
  if (!impl_->initialized) throw std::logic_error("OdeSolver::AdvanceUntilRoot before Reset");
  std::vector<int> found;
  if (t_out == t_) {
    for (int i = 0; i < n_; ++i) y_out[i] = NV_Ith_S(impl_->y, i);
    return found;
  }
  // An interval too short for CVODE (nanoseconds at a sim time of months: two steps of a run a rounding apart;
  // CVODE refuses to start in it after a restart, and a stop time that close makes its step too small for t's
  // precision): one classical Runge-Kutta step over it (error ~ h^5: nothing at these lengths), then a restart
  // there. No event is looked for inside such an interval.
  if (std::abs(t_out - t_) < std::max(1e-6, 1e-12 * std::abs(t_out))) {
    const double h = t_out - t_;
    std::vector<double> y0(n_), k1(n_), k2(n_), k3(n_), k4(n_), tmp(n_);
    for (int i = 0; i < n_; ++i) y0[i] = NV_Ith_S(impl_->y, i);
    auto stage = [&](double t, const std::vector<double>& k, double a, std::vector<double>& out) {
      for (int i = 0; i < n_; ++i) tmp[i] = y0[i] + a * h * k[i];
      impl_->rhs(t, tmp.data(), out.data());
    };
    impl_->rhs(t_, y0.data(), k1.data());
    stage(t_ + 0.5 * h, k1, 0.5, k2);
    stage(t_ + 0.5 * h, k2, 0.5, k3);
    stage(t_out, k3, 1.0, k4);
    for (int i = 0; i < n_; ++i) y0[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    Reset(t_out, y0.data());
    for (int i = 0; i < n_; ++i) y_out[i] = y0[i];
    return found;
  }
  Check(CVodeSetStopTime(impl_->cvode, t_out), "CVodeSetStopTime");
  realtype t_reached = t_;
  int flag;
  // CV_TOO_MUCH_WORK only means max_steps_per_advance internal steps were taken: go on from there.
  do {
    flag = CVode(impl_->cvode, t_out, impl_->y, &t_reached, CV_NORMAL);
  } while (flag == CV_TOO_MUCH_WORK && t_reached < t_out);
  if (flag < 0) {
    throw std::runtime_error("CVode failed with flag " + std::to_string(flag) + " at t = " + std::to_string(t_reached) +
                             " s: " + impl_->last_error);
  }
  t_ = flag == CV_ROOT_RETURN ? t_reached : t_out;
  for (int i = 0; i < n_; ++i) y_out[i] = NV_Ith_S(impl_->y, i);
  if (flag == CV_ROOT_RETURN) {
    std::vector<int> info(impl_->n_roots, 0);
    CVodeGetRootInfo(impl_->cvode, info.data());
    for (int i = 0; i < impl_->n_roots; ++i) {
      if (info[i] != 0) found.push_back(i);
    }
  }
  return found;
}

void OdeSolver::Advance(double t_out, double* y_out) {
  if (!impl_->initialized) throw std::logic_error("OdeSolver::Advance before Reset");
  if (t_out == t_) {
    for (int i = 0; i < n_; ++i) y_out[i] = NV_Ith_S(impl_->y, i);
    return;
  }
  // With event functions set, CVODE stops at each root: go on to t_out (events are then ignored).
  while (t_ != t_out) AdvanceUntilRoot(t_out, y_out);
}

long OdeSolver::rhs_evaluations() const {
  long evals = 0;
  if (impl_->initialized) CVodeGetNumRhsEvals(impl_->cvode, &evals);
  return impl_->rhs_evals_before + evals;
}

long OdeSolver::internal_steps() const {
  long steps = 0;
  if (impl_->initialized) CVodeGetNumSteps(impl_->cvode, &steps);
  return impl_->steps_before + steps;
}

}  // namespace satsim::astro
