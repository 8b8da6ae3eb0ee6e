// Elastic cylinder with frictionless ends against the closed form (homogeneous stress): uniaxial and
// confined, Q1 and Q2.
#include <gtest/gtest.h>

#include <cmath>

#include "fem/material_point.h"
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

// Holds too short for the clock at the time they start (issue: the 3D loop took steps of 0 s forever)
// end at once; a hold of 1e-3 s after a 20 s ramp takes its millisecond; both engines then go on.
TEST(fem_CylinderProtocol, HoldsShorterThanTheClockEndAndTheRunGoesOn) {
  for (bool three_d : {true, false}) {
    Config c = elastic_config(1);
    c.protocol = {load_stress(20e6, 0, 1e6), hold(1e-11), hold(1e-300), hold(1e-3), hold(10)};
    Recorder rec;
    const Result r = three_d ? run(c, rec) : run_material_point(c, rec);
    EXPECT_EQ(r.status, RunStatus::Completed) << three_d;
    ASSERT_FALSE(rec.samples.empty());
    EXPECT_NEAR(rec.samples.back().time, 20 + 1e-3 + 10, 1e-9) << three_d;
    EXPECT_LT(rel(rec.samples.back().axial_stress, 20e6), 5e-3) << three_d;
    for (const auto &s : rec.samples) EXPECT_TRUE(std::isfinite(s.axial_strain));
  }
}
