// Order of the law's time integration on the 3D cylinder (fem/LAW.md §3, §3a): creep to failure with
// frictionless ends (a homogeneous state, so the 0-D ARKODE driver at rtol 1e-10 is the reference t_f) at
// the default step caps and at 2x and 4x them. Halving the caps halves every step of the hold (the steps
// follow the caps), so the t_f error falls 2x per halving for backward Euler and 4x for the trapezoidal
// rule.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "fem/material_point.h"
#include "fem/run.h"
#include "fem_test_util.h"

using namespace rockcreep::fem;
using namespace rockcreep::fem::testing;

namespace {

// The seed-fitted law of validation/cases/fem_*.yaml at 80% of its 44.31 MPa UCS, on the coarse mesh.
Config creep_case(TimeIntegration integration, double cap_factor) {
  Config c;
  c.material = seed_fit_material();
  c.mesh = coarse_mesh();
  c.solver.time_integration = integration;
  c.solver.max_inelastic_increment *= cap_factor;
  c.solver.max_damage_increment *= cap_factor;
  c.protocol.push_back(load_stress(0.8 * 44.31e6, 0, 1e6));
  c.protocol.push_back(hold(std::numeric_limits<double>::infinity(), 0, true));
  return c;
}

struct HoldRun {
  double t_f = 0;
  int hold_steps = 0;
};

HoldRun run_hold(const Config &c) {
  Recorder r;
  const Result result = run(c, r);
  EXPECT_EQ(result.status, RunStatus::Failed);
  HoldRun h;
  h.t_f = result.time_to_failure;
  for (const auto &s : r.samples) h.hold_steps += s.stage == 1;
  return h;
}

double reference_time_to_failure() {
  Recorder r;
  MaterialPointOptions options;
  options.relative_tolerance = 1e-10;
  const Result mp = run_material_point(creep_case(TimeIntegration::BackwardEuler, 1), r, options);
  EXPECT_EQ(mp.status, RunStatus::Failed);
  return mp.time_to_failure;
}

}  // namespace

TEST(fem_TimeIntegration, TrapezoidalIsSecondOrderAndBackwardEulerFirst) {
  const double reference = reference_time_to_failure();
  const double factors[3] = {4, 2, 1};
  double error[2][3];
  int steps[2][3];
  for (int scheme = 0; scheme < 2; ++scheme)
    for (int k = 0; k < 3; ++k) {
      const auto integration = scheme == 0 ? TimeIntegration::BackwardEuler : TimeIntegration::Trapezoidal;
      const HoldRun h = run_hold(creep_case(integration, factors[k]));
      error[scheme][k] = h.t_f / reference - 1;
      steps[scheme][k] = h.hold_steps;
      std::printf("%s, caps x%g: %d hold steps, t_f %.7g s (reference %.7g s), error %+.4f%%\n",
                  scheme == 0 ? "backward Euler" : "trapezoidal", factors[k], h.hold_steps, h.t_f, reference,
                  100 * error[scheme][k]);
    }
  for (int k = 0; k < 2; ++k) {
    // Each halving of the caps about doubles the hold's steps ...
    for (int scheme = 0; scheme < 2; ++scheme) {
      const double more = static_cast<double>(steps[scheme][k + 1]) / steps[scheme][k];
      EXPECT_GT(more, 1.6) << "scheme " << scheme << ", halving " << k;
      EXPECT_LT(more, 2.4) << "scheme " << scheme << ", halving " << k;
    }
    // ... and divides the t_f error by 2 (backward Euler) or 4 (trapezoidal).
    const double be = error[0][k] / error[0][k + 1], tr = error[1][k] / error[1][k + 1];
    EXPECT_GT(be, 1.6) << "backward Euler, halving " << k;
    EXPECT_LT(be, 2.5) << "backward Euler, halving " << k;
    EXPECT_GT(tr, 3.0) << "trapezoidal, halving " << k;
    EXPECT_LT(tr, 5.5) << "trapezoidal, halving " << k;
  }
  // At 4x the caps (about a quarter of the steps) the trapezoidal t_f is closer than backward Euler's at
  // the default caps.
  EXPECT_LT(std::abs(error[1][0]), std::abs(error[0][2]));
}
