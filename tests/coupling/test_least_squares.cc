// The bounded least-squares optimiser of `rockcreep calibrate` on problems with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "coupling/least_squares.h"

using namespace rockcreep::coupling;

namespace {
LeastSquaresProblem problem(std::size_t n, double lo, double hi,
                            std::function<std::vector<double>(const std::vector<double> &)> f, double tol) {
  LeastSquaresProblem p;
  p.n = n;
  p.lo.assign(n, lo), p.hi.assign(n, hi), p.fd_step.assign(n, 1e-3);
  p.residuals = std::move(f);
  p.done = [tol](const std::vector<double> &r) {
    for (double v : r)
      if (std::fabs(v) > tol) return false;
    return true;
  };
  return p;
}
}  // namespace

TEST(coupling_LeastSquares, SolvesALinearSystem) {
  std::vector<double> x;
  ASSERT_TRUE(solve_linear({2, 1, 1, 3}, {3, 5}, x));
  EXPECT_NEAR(x[0], 0.8, 1e-14);
  EXPECT_NEAR(x[1], 1.4, 1e-14);
  EXPECT_FALSE(solve_linear({1, 2, 2, 4}, {1, 2}, x));  // singular
}

TEST(coupling_LeastSquares, LinearResidualsTakeOneStepAfterTheJacobian) {
  // r = A x - b, square and well conditioned: forward differences give the exact Jacobian, so the first
  // step lands on the solution (if it fits the trust radius: the start is within 0.5 of it).
  const auto p = problem(
      2, -10, 10,
      [](const std::vector<double> &x) {
        return std::vector<double>{2 * x[0] + x[1] - 1.1, x[0] - x[1] + 0.4};
      },
      1e-9);
  const auto s = minimise(p, {0.2, 0.3}, 20);
  EXPECT_NEAR(s.x[0], 0.7 / 3, 1e-9);
  EXPECT_NEAR(s.x[1], 1.1 - 1.4 / 3, 1e-9);
  EXPECT_EQ(s.evaluations, 4);  // start, two differences, one step
}

TEST(coupling_LeastSquares, NonlinearRootsWithBroydenUpdates) {
  // r = (x0^2 - 2, exp(x1) - 3): the root (sqrt 2, ln 3), from a start 1 away in each parameter.
  const auto p = problem(
      2, -5, 5,
      [](const std::vector<double> &x) {
        return std::vector<double>{x[0] * x[0] - 2, std::exp(x[1]) - 3};
      },
      1e-8);
  const auto s = minimise(p, {0.5, 0.1}, 40);
  EXPECT_NEAR(s.x[0], std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(s.x[1], std::log(3.0), 1e-6);
  EXPECT_LT(s.evaluations, 40);
}

TEST(coupling_LeastSquares, MoreParametersThanTargetsAndBounds) {
  // One target, two parameters: any x0 + x1 = 1 solves it; the damped step finds one. With x1 bounded
  // at 0.2 and x0 at 0.3 the sum cannot pass 0.5: the best point sits on both bounds.
  const auto f = [](const std::vector<double> &x) { return std::vector<double>{x[0] + x[1] - 1}; };
  const auto s = minimise(problem(2, -3, 3, f, 1e-9), {0, 0}, 20);
  EXPECT_NEAR(s.x[0] + s.x[1], 1.0, 1e-8);
  auto bounded = problem(2, -3, 3, f, 1e-9);
  bounded.hi = {0.3, 0.2};
  const auto b = minimise(bounded, {0, 0}, 20);
  EXPECT_NEAR(b.x[0], 0.3, 1e-12);
  EXPECT_NEAR(b.x[1], 0.2, 1e-12);
  EXPECT_NEAR(b.r[0], -0.5, 1e-12);
}

TEST(coupling_LeastSquares, StopsAtTheEvaluationBudgetWithTheBestPointSeen) {
  int calls = 0;
  const auto p = problem(
      1, -10, 10,
      [&](const std::vector<double> &x) {
        ++calls;
        return std::vector<double>{std::atan(x[0] - 3)};  // flat far away: slow progress
      },
      1e-12);
  const auto s = minimise(p, {-9}, 5);
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(s.evaluations, 5);
  EXPECT_GT(s.x[0], -9);  // it moved towards the root
}

TEST(coupling_LeastSquares, APointThatMeetsTheTargetsEndsTheSearchEvenWithALargerNorm) {
  // r = (1.2 - x, 3 x), tolerance 1 on each: the start x = 0 misses the first target (|r|^2 1.44); the
  // forward difference at x = 0.3 meets both, (0.9, 0.9), with the larger |r|^2 1.62. That point is the
  // answer, and the search stops there.
  auto p = problem(
      1, -1, 1,
      [](const std::vector<double> &x) {
        return std::vector<double>{1.2 - x[0], 3 * x[0]};
      },
      1.0);
  p.fd_step = {0.3};
  const auto s = minimise(p, {0.0}, 10);
  EXPECT_DOUBLE_EQ(s.x[0], 0.3);
  EXPECT_TRUE(p.done(s.r));
  EXPECT_EQ(s.evaluations, 2);
}

TEST(coupling_LeastSquares, TrustRegionStepsAreMeasuredInEachParametersScale) {
  // A linear target 2 away: with a unit of 0.1 for the parameter, the first step after the Jacobian may
  // move it by at most 0.5 x 0.1 (the starting radius); the radius grows as the steps keep paying.
  std::vector<double> seen;
  auto p = problem(
      1, -10, 10,
      [&](const std::vector<double> &x) {
        seen.push_back(x[0]);
        return std::vector<double>{x[0] - 2};
      },
      1e-9);
  p.scale = {0.1};
  const auto s = minimise(p, {0}, 40);
  ASSERT_GE(seen.size(), 4u);
  // Start, forward difference, first step: within the radius, and not far inside it (the damping grows by
  // factors of 3 until the step fits).
  EXPECT_LE(seen[2], 0.05 + 1e-12);
  EXPECT_GT(seen[2], 0.05 / 4);
  EXPECT_NEAR(s.x[0], 2.0, 1e-9);
}

TEST(coupling_LeastSquares, TwoPhasesShareTheJacobian) {
  // Phase 1 on cheaper residuals that miss the true ones by a constant offset (one seed of several), then
  // phase 2 on the true ones from phase 1's point with its Jacobian: no forward differences in phase 2,
  // and the true root after one step, since the two residuals share the Jacobian of a linear problem.
  auto truth = [](const std::vector<double> &x) {
    return std::vector<double>{2 * x[0] + x[1] - 1.1, x[0] - x[1] + 0.4};
  };
  auto cheap = [&](const std::vector<double> &x) {
    auto r = truth(x);
    r[0] += 0.05, r[1] -= 0.02;
    return r;
  };
  const auto first = minimise(problem(2, -10, 10, cheap, 1e-9), {0.2, 0.3}, 20);
  EXPECT_EQ(first.evaluations, 4);  // start, two differences, one step
  ASSERT_EQ(first.jacobian.size(), 2u);
  EXPECT_NEAR(first.jacobian[0][0], 2, 1e-6);
  EXPECT_NEAR(first.jacobian[1][1], -1, 1e-6);
  auto p = problem(2, -10, 10, truth, 1e-9);
  p.initial_jacobian = first.jacobian;
  std::vector<std::string> log;
  const auto second = minimise(p, first.x, 20, [&](const std::string &m) { log.push_back(m); });
  EXPECT_EQ(second.evaluations, 2);  // the start and one step
  EXPECT_NEAR(second.x[0], 0.7 / 3, 1e-9);
  EXPECT_NEAR(second.x[1], 1.1 - 1.4 / 3, 1e-9);
  ASSERT_FALSE(log.empty());
  EXPECT_NE(log.front().find("carried over"), std::string::npos) << log.front();
  // The trust radius goes on too: a phase given a small one takes a first step no longer than it
  // (x scale; the damping that fits it may leave it shorter), where the exact Jacobian alone would jump
  // to the root; the radius it ends with is returned.
  auto q = problem(2, -10, 10, truth, 1e-9);
  q.initial_jacobian = first.jacobian;
  q.initial_radius = 0.01;
  std::vector<std::vector<double>> xs;
  auto q_logged = q;
  q_logged.residuals = [&](const std::vector<double> &x) {
    xs.push_back(x);
    return truth(x);
  };
  const auto third = minimise(q_logged, {0.2, 0.3}, 2);
  ASSERT_EQ(xs.size(), 2u);
  EXPECT_LE(std::max(std::fabs(xs[1][0] - 0.2), std::fabs(xs[1][1] - 0.3)), 0.01 + 1e-12);
  EXPECT_GT(std::max(std::fabs(xs[1][0] - 0.2), std::fabs(xs[1][1] - 0.3)), 0.001);  // damped, not zero
  EXPECT_DOUBLE_EQ(third.radius, 0.02);                                              // a good step doubles it
}

// The design fit recovers a linear map's slopes exactly from scattered points, and the least-squares
// slopes of noisy ones (here, symmetric noise that cancels in the fit); a parameter the points never vary
// leaves the system singular and gets zero slopes.
TEST(coupling_LeastSquares, LinearFitSlopesOverADesign) {
  const std::vector<std::vector<double>> x = {{0, 0}, {1, 0.2}, {-0.5, 1}, {0.3, -0.7}, {0.9, 0.8}};
  std::vector<std::vector<double>> r;
  for (const auto &p : x) r.push_back({3 + 2 * p[0] - p[1], -1 + 0.5 * p[1]});
  const auto b = linear_fit_slopes(x, r);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_NEAR(b[0][0], 2, 1e-12);
  EXPECT_NEAR(b[0][1], -1, 1e-12);
  EXPECT_NEAR(b[1][0], 0, 1e-12);
  EXPECT_NEAR(b[1][1], 0.5, 1e-12);
  // y = 2 x + noise on four points symmetric about x = 0.5 (noise +e at the ends, -e inside): the slope
  // of the least-squares line is 2 exactly.
  const auto n =
      linear_fit_slopes({{0}, {1.0 / 3}, {2.0 / 3}, {1}}, {{0.1}, {2.0 / 3 - 0.1}, {4.0 / 3 - 0.1}, {2.1}});
  EXPECT_NEAR(n[0][0], 2, 1e-12);
  const auto s = linear_fit_slopes({{0, 1}, {1, 1}, {2, 1}}, {{0}, {1}, {2}});
  EXPECT_EQ(s[0], (std::vector<double>{0, 0}));
}
