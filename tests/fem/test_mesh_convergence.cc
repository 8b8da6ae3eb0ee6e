// Mesh convergence of the time to failure (label long). With bonded ends the stress is not homogeneous:
// the restrained ends creep less and the stress is singular at their rims, where damage starts. With a
// local damage drive t_f falls with the cell size (no length scale); with the nonlocal drive of
// fem/LAW.md §2a over l = 6 mm it converges. Meshes: refinements 1, 2, 3 of a cylinder with 4 coarse
// cells along the axis (cells of about 12, 6 and 3 mm; 675, 4,539 and 33,363 Q1 DoFs), the tests' fast
// creep law at 80% of the reference UCS.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "fem/run.h"
#include "fem_test_util.h"

using namespace rockcreep::fem;
using namespace rockcreep::fem::testing;

namespace {

double time_to_failure(int refinements, double nonlocal_length) {
  Config c;
  c.material = fast_creep_material();
  c.material.nonlocal_length = nonlocal_length;
  c.mesh.bonded_ends = true;
  c.mesh.refinements = refinements;
  c.mesh.axial_subdivisions = 4;
  c.solver.initial_timestep = 10;
  c.solver.max_timestep = 2000;
  c.solver.max_damage_increment = 0.005;
  c.protocol.push_back(load_stress(0.8 * c.material.reference_ucs));
  c.protocol.push_back(hold(std::numeric_limits<double>::infinity(), 0, true));
  Recorder rec;
  const Result result = run(c, rec);
  EXPECT_EQ(result.status, RunStatus::Failed) << "refinements " << refinements;
  std::printf("l = %g mm, refinements %d: %lld DoFs, t_f %.6g s, %lld steps, %.1f s wall\n",
              1e3 * nonlocal_length, refinements, static_cast<long long>(result.dofs), result.time_to_failure,
              static_cast<long long>(result.steps), result.wall_time);
  return result.time_to_failure;
}

}  // namespace

// Measured (Release, 3.6 min on a quiet machine): nonlocal 4,511 / 4,468 / 4,436 s (changes 0.97%, 0.73%);
// local 3,320 / 2,628 s on the first two meshes (26%).
TEST(fem_MeshConvergence, TimeToFailureConvergesWithNonlocalDamage) {
  const double l = 0.006;
  const double tf1 = time_to_failure(1, l), tf2 = time_to_failure(2, l), tf3 = time_to_failure(3, l);
  const double d1 = std::abs(tf2 - tf1), d2 = std::abs(tf3 - tf2);
  std::printf("nonlocal t_f changes: %.3g%% (1 -> 2), %.3g%% (2 -> 3)\n", 100 * d1 / tf2, 100 * d2 / tf3);
  EXPECT_LT(d2, d1) << "t_f: " << tf1 << ", " << tf2 << ", " << tf3 << " s";
  EXPECT_LT(d2 / tf3, 0.01);
  // The same meshes with the local drive: the first refinement moves t_f many times more.
  const double local1 = time_to_failure(1, 0), local2 = time_to_failure(2, 0);
  std::printf("local t_f change: %.3g%% (1 -> 2)\n", 100 * std::abs(local2 - local1) / local2);
  EXPECT_GT(std::abs(local2 - local1), 5 * d1);
}
