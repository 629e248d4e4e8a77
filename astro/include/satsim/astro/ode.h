// A thin RAII wrapper of SUNDIALS CVODE for the plant's ordinary differential equations.
//
// Non-stiff orbit and attitude equations: Adams-Moulton with fixed-point (functional) iteration,
// so no Jacobian is needed. Every call to Advance() stops exactly at t_out (CVodeSetStopTime):
// inputs held piecewise constant between steps never get smeared over a step boundary, and
// Reset() restarts the method after a discontinuity (a new actuator command).
#pragma once

#include <functional>
#include <memory>
#include <vector>

namespace satsim::astro {

class OdeSolver {
 public:
  using Rhs = std::function<void(double t, const double* y, double* y_dot)>;
  // Event functions g_i(t, y): CVODE finds their zero crossings (root finding) during integration.
  using Roots = std::function<void(double t, const double* y, double* g)>;
  struct Options {
    double rel_tol = 1e-10;
    std::vector<double> abs_tol;   // one per state component (size n), or one value for all
    long max_steps_per_advance = 1000000;
    int max_order = 12;            // Adams order limit (1..12)
  };

  OdeSolver(int n, Rhs rhs, const Options& options);
  ~OdeSolver();
  OdeSolver(const OdeSolver&) = delete;
  OdeSolver& operator=(const OdeSolver&) = delete;

  // (Re)starts the integration at t0 from y0.
  void Reset(double t0, const double* y0);
  // Integrates from the current time to t_out and writes the state there into y_out.
  // Throws std::runtime_error with CVODE's flag on failure.
  void Advance(double t_out, double* y_out);
  // Event functions; direction per function: +1 rising only, -1 falling only, 0 both.
  // Call before Reset().
  void SetRoots(int n, Roots g, const std::vector<int>& directions);
  // Integrates toward t_out but stops at the first zero crossing of an event function: returns the
  // indices of the functions that crossed there (time() tells when), or nothing if t_out was reached.
  std::vector<int> AdvanceUntilRoot(double t_out, double* y_out);
  // Overwrites the state at the current time (e.g. after a quaternion renormalization) and restarts.
  void SetState(const double* y);

  double time() const { return t_; }
  int size() const { return n_; }
  long rhs_evaluations() const;
  long internal_steps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int n_;
  double t_ = 0.0;
};

}  // namespace satsim::astro
