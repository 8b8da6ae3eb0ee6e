// Pillars on the FEM's prism: a square or round section between rigid platens with Coulomb friction
// (fem/config.h Mesh::platen_friction, rigid_platens).
//  - frictionless rigid platens leave the stress homogeneous: the closed form, square and round;
//  - friction between the limits: mu = 0 is frictionless, a large mu is the bonded end, the apparent
//    modulus grows with mu and with width / height, and converges under refinement;
//  - creep: a frictionless square pillar creeps to failure as the frictionless cylinder does (both
//    homogeneous), and friction makes a squat pillar outlive a slender one at the same mean stress.
#include <gtest/gtest.h>

#include <cmath>

#include "fem/run.h"
#include "fem_test_util.h"

using namespace rockcreep::fem;
using namespace rockcreep::fem::testing;

namespace {

Config pillar(double width, double height, double friction, SectionShape shape = SectionShape::Square) {
  Config c;
  c.material = elastic_material();
  c.mesh.shape = shape;
  c.mesh.diameter = width;
  c.mesh.height = height;
  c.mesh.platen_friction = friction;
  c.mesh.rigid_platens = true;
  c.mesh.refinements = shape == SectionShape::Round ? 1 : 0;
  c.mesh.axial_subdivisions = 2;
  c.solver.min_steps_per_ramp = 4;
  c.solver.initial_timestep = 1;
  c.solver.max_timestep = 1e6;
  return c;
}

// Mean stress over axial strain after an elastic load to `sigma`, Pa.
double apparent_modulus(Config c, double sigma = 20e6) {
  c.protocol = {load_stress(sigma, 0, sigma / 10)};
  Recorder rec;
  const Result r = run(c, rec);
  EXPECT_EQ(r.status, RunStatus::Completed);
  const HistorySample &s = rec.samples.back();
  EXPECT_LT(rel(s.axial_stress, sigma), 1e-6) << "the rigid platen carries the load";
  return s.axial_stress / s.axial_strain;
}

}  // namespace

TEST(fem_Pillar, FrictionlessRigidPlatensGiveTheHomogeneousClosedForm) {
  for (const SectionShape shape : {SectionShape::Square, SectionShape::Round}) {
    Config c = pillar(2.0, 1.0, 0, shape);
    const double sigma = 20e6, E = c.material.youngs_modulus, nu = c.material.poisson_ratio;
    c.protocol = {load_stress(sigma, 0, sigma / 10)};
    Recorder rec;
    run(c, rec);
    const HistorySample &s = rec.samples.back();
    EXPECT_LT(rel(s.axial_stress, sigma), 1e-6);
    EXPECT_LT(rel(s.axial_strain, sigma / E), 1e-6);
    EXPECT_LT(rel(s.lateral_strain, -nu * sigma / E), 1e-6);
  }
}

// Bonded ends of a squat elastic prism stiffen it; Coulomb friction lies between frictionless and bonded
// and approaches the bonded end as it grows (the penalty spring adds 1/10 of a cell's compliance, so
// a sticking end is a little softer than a bonded one).
TEST(fem_Pillar, FrictionLiesBetweenFrictionlessAndBondedEnds) {
  const double E = elastic_material().youngs_modulus;
  Config bonded = pillar(2.0, 1.0, 0);
  bonded.mesh.bonded_ends = true;
  const double e_bonded = apparent_modulus(bonded);
  const double e0 = apparent_modulus(pillar(2.0, 1.0, 0));
  const double e_low = apparent_modulus(pillar(2.0, 1.0, 0.02));
  const double e_mid = apparent_modulus(pillar(2.0, 1.0, 0.1));
  const double e_high = apparent_modulus(pillar(2.0, 1.0, 5.0));
  EXPECT_LT(rel(e0, E), 1e-6);
  EXPECT_GT(e_bonded, 1.05 * E) << "bonded ends stiffen a w/h = 2 prism";
  EXPECT_GT(e_low, e0 * (1 + 1e-4));
  EXPECT_GT(e_mid, e_low);
  EXPECT_GT(e_high, e_mid);
  EXPECT_LE(e_high, e_bonded * (1 + 1e-3));
  EXPECT_GT((e_high - E) / (e_bonded - E), 0.85) << e_high / E << " against bonded " << e_bonded / E;
}

// The end constraint matters less the more slender the pillar: the stiffening of bonded ends falls with
// width / height (and is small below w/h = 0.5).
TEST(fem_Pillar, EndConstraintFadesWithSlenderness) {
  const double E = elastic_material().youngs_modulus;
  auto stiffening = [&](double width, double height, int axial) {
    Config c = pillar(width, height, 0);
    c.mesh.bonded_ends = true;
    c.mesh.axial_subdivisions = axial;
    return apparent_modulus(c) / E - 1;
  };
  const double squat = stiffening(2.0, 1.0, 2), cube = stiffening(1.0, 1.0, 2),
               slender = stiffening(1.0, 2.0, 4);
  EXPECT_GT(squat, cube);
  EXPECT_GT(cube, slender);
  EXPECT_GT(slender, 0);
  EXPECT_LT(slender, 0.5 * cube);
}

// Refinement: the apparent modulus with friction converges (each refinement changes it by less than
// half the change of the one before).
TEST(fem_Pillar, FrictionalModulusConvergesUnderRefinement) {
  double e[3];
  for (int r = 0; r < 3; ++r) {
    Config c = pillar(2.0, 1.0, 0.3);
    c.mesh.axial_subdivisions = 1;
    c.mesh.refinements = r;
    e[r] = apparent_modulus(c);
  }
  EXPECT_GT(std::abs(e[1] - e[0]), 0);
  EXPECT_LT(std::abs(e[2] - e[1]), 0.5 * std::abs(e[1] - e[0])) << e[0] << " " << e[1] << " " << e[2];
}

// Frictionless rigid platens keep a creeping square pillar homogeneous: it fails when the frictionless
// cylinder does (the same law at the same stress), and its zones fill it at once.
TEST(fem_Pillar, FrictionlessSquarePillarCreepsLikeTheCylinder) {
  const double sigma = 0.8 * fast_creep_material().reference_ucs;
  auto creep = [&](Config c) {
    c.material = fast_creep_material();
    c.solver.max_timestep = 3600;
    c.protocol = {load_stress(sigma, 0, sigma / 10), hold(1e7)};
    Recorder rec;
    Result r = run(c, rec);
    EXPECT_EQ(r.status, RunStatus::Failed);
    return std::make_pair(r, rec.samples);
  };
  Config cylinder;
  cylinder.mesh = coarse_mesh();
  cylinder.solver = pillar(1, 1, 0).solver;
  const auto [round, round_samples] = creep(cylinder);
  const auto [square, square_samples] = creep(pillar(0.05, 0.1, 0));
  ASSERT_GT(round.time_to_failure, 0);
  EXPECT_LT(rel(square.time_to_failure, round.time_to_failure), 0.01)
      << square.time_to_failure << " against " << round.time_to_failure;
  // Homogeneous: every point yields and, past the threshold, is damaged at once, to the full depth.
  const HistorySample &last = square_samples.back();
  EXPECT_NEAR(last.yielded_fraction, 1.0, 1e-9);
  EXPECT_NEAR(last.yielded_depth, 0.025, 0.025 * 0.3);
}

// At the same mean vertical stress, a squat pillar with frictional ends is confined at its core and
// outlives a slender one; with friction, damage starts at the sides (spalling) before the core.
TEST(fem_Pillar, SquatFrictionalPillarOutlivesSlenderOne) {
  const double sigma = 0.8 * fast_creep_material().reference_ucs;
  auto creep = [&](double width, double height, int axial) {
    Config c = pillar(width, height, 0.5);
    c.material = fast_creep_material();
    c.mesh.axial_subdivisions = axial;
    c.solver.max_timestep = 3600;
    c.protocol = {load_stress(sigma, 0, sigma / 10), hold(1e7)};
    Recorder rec;
    const Result r = run(c, rec);
    return std::make_pair(r, rec.samples);
  };
  const auto [squat, squat_samples] = creep(2.0, 1.0, 2);
  const auto [slender, slender_samples] = creep(0.5, 1.0, 4);
  ASSERT_EQ(slender.status, RunStatus::Failed);
  const double squat_life = squat.status == RunStatus::Failed ? squat_samples.back().time : 1e7;
  EXPECT_GT(squat_life, 1.5 * slender_samples.back().time)
      << "squat " << squat_life << " s, slender " << slender_samples.back().time << " s";
  // Friction confines the squat pillar's core: its damage is largest in the cells at its sides.
  const HistorySample &last = squat_samples.back();
  EXPECT_GT(last.max_damage, 0);
  EXPECT_DOUBLE_EQ(last.max_surface_damage, last.max_damage);
}

TEST(fem_Pillar, BadPlatenSettingsAreRefused) {
  Config c = pillar(2.0, 1.0, -0.1);
  c.protocol = {load_stress(1e6)};
  try {
    validate(c);
    FAIL() << "negative friction accepted";
  } catch (const ConfigError &e) {
    EXPECT_NE(std::string(e.what()).find("mesh.platen_friction"), std::string::npos) << e.what();
  }
  c.mesh.platen_friction = 0.5;
  c.mesh.lateral_subdivisions = 3;
  try {
    validate(c);
    FAIL() << "odd lateral subdivisions accepted";
  } catch (const ConfigError &e) {
    EXPECT_NE(std::string(e.what()).find("mesh.lateral_subdivisions"), std::string::npos) << e.what();
  }
}
