// Mesh convergence of the time to failure (label long). With bonded ends the stress is not homogeneous:
// the restrained ends creep less and the failure starts in the free middle, so t_f depends on the mesh.
// On three global refinements (1, 2, 3: 225, 1,335 and 9,099 Q1 DoFs) the change of t_f must shrink with
// refinement, and the finest two must agree within 2%.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "fem/run.h"
#include "fem_test_util.h"

using namespace rockcreep::fem;
using namespace rockcreep::fem::testing;

TEST(fem_MeshConvergence, TimeToFailureConverges) {
  double tf[3];
  for (int i = 0; i < 3; ++i) {
    const int r = i + 1;
    Config c;
    c.material = fast_creep_material();
    c.mesh.bonded_ends = true;
    c.mesh.refinements = r;
    c.mesh.axial_subdivisions = 1;
    c.solver.initial_timestep = 10;
    c.solver.max_timestep = 2000;
    c.solver.max_inelastic_increment = 1e-4;
    c.solver.max_damage_increment = 0.005;
    c.protocol.push_back(load_stress(0.8 * c.material.reference_ucs));
    c.protocol.push_back(hold(std::numeric_limits<double>::infinity(), 0, true));
    Recorder rec;
    const Result result = run(c, rec);
    ASSERT_EQ(result.status, RunStatus::Failed) << "refinements " << r;
    tf[i] = result.time_to_failure;
    std::printf("refinements %d: %lld DoFs, t_f %.6g s, %lld steps, %.1f s wall\n", r,
                static_cast<long long>(result.dofs), tf[i], static_cast<long long>(result.steps),
                result.wall_time);
  }
  const double d1 = std::abs(tf[1] - tf[0]), d2 = std::abs(tf[2] - tf[1]);
  EXPECT_LT(d2, d1) << "t_f: " << tf[0] << ", " << tf[1] << ", " << tf[2] << " s";
  EXPECT_LT(rel(tf[2], tf[1]), 0.02);
  std::printf("t_f changes: %.3g%% (1 -> 2), %.3g%% (2 -> 3)\n", 100 * d1 / tf[1], 100 * d2 / tf[2]);
}
