// Bounded nonlinear least squares for expensive, derivative-free residuals (DEM calibration).
//
// Trust-region Levenberg-Marquardt: the Jacobian comes from one forward difference per parameter at the
// start point and is kept up to date by Broyden's rank-one update after every step, so each step costs
// one evaluation of the residuals. A step minimises |r + J dx|^2 + mu |dx/scale|^2 with mu raised until
// every |dx_j| fits the trust radius x scale_j (radius 0.5 at the start unless the problem gives one, at
// most 1); it doubles after a step
// that achieved more than half the predicted decrease and halves after a poor or rejected one. Two rejected
// steps in a row measure the Jacobian again at the current point. Parameters are clamped to their bounds.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace rockcreep::coupling {

struct LeastSquaresProblem {
  std::size_t n = 0;            // parameters
  std::vector<double> lo, hi;   // bounds on each parameter
  std::vector<double> fd_step;  // forward-difference step of each parameter
  std::vector<double> scale;    // trust-region unit of each parameter (empty: 1 for all)
  std::function<std::vector<double>(const std::vector<double> &)> residuals;  // one evaluation per call
  std::function<bool(const std::vector<double> &)> done;                      // success test on residuals
  // Optional: cheaper residuals of the same definition (e.g. fewer samples) for the forward differences,
  // taken about the current point; they do not count as evaluations and never become the solution.
  std::function<std::vector<double>(const std::vector<double> &)> jacobian_residuals;
  // Optional: the Jacobian at x0 (one row per residual), e.g. from an earlier phase on cheaper residuals;
  // given, no forward differences are taken at the start.
  std::vector<std::vector<double>> initial_jacobian;
  double initial_radius = 0.5;  // trust radius of the first step (a later phase: the last one's)
};

struct LeastSquaresSolution {
  std::vector<double> x, r;  // the best point evaluated and its residuals
  int evaluations = 0;
  int jacobian_evaluations = 0;               // of jacobian_residuals
  std::vector<std::vector<double>> jacobian;  // the Broyden-updated Jacobian at the last point accepted
  double radius = 0.5;                        // the trust radius the next step would have had
};

// Minimises |residuals(x)|^2 from x0 with at most max_evaluations evaluations; stops early when done(r).
LeastSquaresSolution minimise(const LeastSquaresProblem &problem, std::vector<double> x0, int max_evaluations,
                              const std::function<void(const std::string &)> &log = {});

// Slopes B (one row per residual, one column per parameter) of the least-squares fit r(x) ~ a + B x over
// the points x[p] with residuals r[p]: the Jacobian of the best linear model over a design. Exact for
// linear residuals when the points span every parameter (at least n + 1 points in general position);
// a residual whose normal equations are singular gets zero slopes.
std::vector<std::vector<double>> linear_fit_slopes(const std::vector<std::vector<double>> &x,
                                                   const std::vector<std::vector<double>> &r);

// Sum of squares of the residuals.
double norm2(const std::vector<double> &r);

// Solves A x = b (n x n, row-major) by Gaussian elimination with partial pivoting; false if singular.
bool solve_linear(std::vector<double> a, std::vector<double> b, std::vector<double> &x);

}  // namespace rockcreep::coupling
