// Bounded nonlinear least squares through PETSc TAO, for fits whose residuals come from a simulation:
// minimise sum_i r_i(x)^2 over lower <= x <= upper. POUNDERS (derivative-free, a quadratic model of every
// residual in a trust region) is the default; it suits residuals that are costly or a little noisy, as
// the 0-D driver's are (an adaptive integrator). The caller scales x so that a unit step is a sizeable
// change of every parameter (e.g. ln of a rate), and the residuals so that 1 is a miss of one tolerance.
// PETSc is initialised on first use (with MPI, as the FEM does).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace rockcreep::fem {

struct TaoLeastSquaresOptions {
  std::string method =
      "pounders";               // a TAO least-squares type: "pounders" (or "brgn" with finite differences)
  int max_evaluations = 400;    // residual evaluations
  double initial_radius = 0.5;  // initial trust radius, in units of x
  double gradient_tolerance = 1e-7;  // stop when the model gradient of 1/2 |r|^2 is below this
};

struct TaoLeastSquaresResult {
  std::vector<double> x;         // the best point evaluated
  std::vector<double> residual;  // r(x)
  double norm = 0;               // |r(x)|
  int evaluations = 0;
  int iterations = 0;
  std::string reason;  // TAO's converged reason, e.g. CONVERGED_GATOL or DIVERGED_MAXFCN
};

// residual(x, r) fills r (size m). on_iteration (may be empty) receives the iteration count, the best
// |r| so far and the best x after every TAO iteration. Throws std::runtime_error on a PETSc error, and
// rethrows what residual throws.
TaoLeastSquaresResult tao_least_squares(
    const std::function<void(const std::vector<double> &, std::vector<double> &)> &residual,
    const std::vector<double> &x0, const std::vector<double> &lower, const std::vector<double> &upper, int m,
    const TaoLeastSquaresOptions &options = {},
    const std::function<void(int, double, const std::vector<double> &)> &on_iteration = {});

}  // namespace rockcreep::fem
