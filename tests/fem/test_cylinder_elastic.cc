// Elastic cylinder with frictionless ends against the closed form (homogeneous stress): uniaxial and
// confined, Q1 and Q2.
#include <gtest/gtest.h>

#include "fem/run.h"
#include "fem_test_util.h"

using namespace rockcreep::fem;
using namespace rockcreep::fem::testing;

namespace {
Config elastic_config(int degree) {
  Config c;
  c.material = elastic_material();
  c.mesh.degree = degree;
  c.mesh.refinements = 1;
  c.solver.min_steps_per_ramp = 1;
  c.solver.max_timestep = 1e6;
  c.solver.initial_timestep = 1e3;
  return c;
}
}  // namespace

class fem_CylinderElastic : public ::testing::TestWithParam<int> {};

TEST_P(fem_CylinderElastic, UniaxialStressMatchesClosedForm) {
  Config c = elastic_config(GetParam());
  const double sigma = 20e6, E = c.material.youngs_modulus, nu = c.material.poisson_ratio;
  c.protocol.push_back(load_stress(sigma));
  Recorder rec;
  const Result r = run(c, rec);
  EXPECT_EQ(r.status, RunStatus::Completed);
  ASSERT_GE(rec.samples.size(), 2u);
  const HistorySample &s = rec.samples.back();
  EXPECT_LT(rel(s.axial_stress, sigma), 5e-3);
  EXPECT_LT(rel(s.axial_strain, sigma / E), 5e-3);
  EXPECT_LT(rel(s.lateral_strain, -nu * sigma / E), 5e-3);
  EXPECT_LT(rel(s.volumetric_strain, (1 - 2 * nu) * sigma / E), 5e-3);
  EXPECT_GT(r.dofs, 0);
}

TEST_P(fem_CylinderElastic, ConfinedMatchesClosedForm) {
  Config c = elastic_config(GetParam());
  const double s1 = 35e6, s3 = 10e6, E = c.material.youngs_modulus, nu = c.material.poisson_ratio;
  c.protocol.push_back(confine(s3));
  c.protocol.push_back(load_stress(s1, s3));
  Recorder rec;
  run(c, rec);
  const HistorySample &s = rec.samples.back();
  EXPECT_LT(rel(s.axial_stress, s1), 5e-3);
  EXPECT_DOUBLE_EQ(s.confining_stress, s3);
  EXPECT_LT(rel(s.axial_strain, (s1 - 2 * nu * s3) / E), 5e-3);
  EXPECT_LT(rel(s.lateral_strain, (s3 - nu * (s1 + s3)) / E), 5e-3);
}

INSTANTIATE_TEST_SUITE_P(Degrees, fem_CylinderElastic, ::testing::Values(1, 2));
