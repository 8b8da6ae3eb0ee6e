// Physics of the 3D cylinder on coarse meshes (default suite): constant-strain-rate compression has a peak
// (UCS) that confinement raises; confinement slows creep and delays failure; damage persists through an
// unload-reload cycle; bonded ends. Frictionless ends give a homogeneous state, so the 3D model must
// reproduce the 0-D ARKODE driver of the same law (fem/material_point.h) on any mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fem/material_point.h"
#include "fem/run.h"
#include "fem_test_util.h"

using namespace rockcreep::fem;
using namespace rockcreep::fem::testing;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Config fast_config() {
  Config c;
  c.material = fast_creep_material();
  c.mesh = coarse_mesh();
  c.solver.initial_timestep = 10;
  c.solver.max_timestep = 2000;
  c.solver.max_inelastic_increment = 1e-4;
  c.solver.max_damage_increment = 0.005;
  return c;
}

// Constant-strain-rate compression at sigma3 (0: uniaxial) to 70% of the peak after it.
Config compression(double sigma3) {
  Config c = fast_config();
  c.solver.initial_timestep = 1;
  c.solver.max_timestep = 5;
  if (sigma3 > 0) c.protocol.push_back(confine(sigma3));
  c.protocol.push_back(load_strain(1e-5, sigma3));
  return c;
}

// Load at 1 MPa/s to sigma1 - sigma3 = q over sigma3, then hold until failure.
Config creep(double q, double sigma3) {
  Config c = fast_config();
  if (sigma3 > 0) c.protocol.push_back(confine(sigma3));
  c.protocol.push_back(load_stress(q + sigma3, sigma3));
  c.protocol.push_back(hold(kInf, sigma3, true));
  return c;
}

double last_stress(const Recorder &r) { return r.samples.back().axial_stress; }

}  // namespace

// The law softens once damage outruns the growth of the effective stress, so a strain-controlled test
// has a peak; the stage ends on the post-peak drop to 70% of it, well before its 2% strain limit. The
// Drucker-Prager equivalent stress s = q - mu p falls with sigma3, so the confined peak is higher, by more
// than sigma3 itself (the factor is (1 + 2mu/3)/(1 - mu/3) = 1.75 for mu = 0.6 at equal s, and rate effects
// keep it above 1). The frictionless 3D cylinder matches the 0-D driver's peak within 1%.
TEST(fem_Ucs, PeakExistsAndConfinementRaisesIt) {
  double peak_3d[2], peak_0d[2];
  const double sigma3[2] = {0, 10e6};
  for (int i = 0; i < 2; ++i) {
    const Config c = compression(sigma3[i]);
    Recorder fem_rec, mp_rec;
    const Result fem = run(c, fem_rec);
    const Result mp = run_material_point(c, mp_rec);
    peak_3d[i] = fem.peak_axial_stress, peak_0d[i] = mp.peak_axial_stress;
    EXPECT_NE(fem.status, RunStatus::Failed) << "sigma3 = " << sigma3[i];
    EXPECT_GT(fem.peak_axial_stress, sigma3[i] + 10e6);
    EXPECT_LT(last_stress(fem_rec), 0.71 * fem.peak_axial_stress) << "no post-peak drop";
    EXPECT_LT(fem_rec.samples.back().axial_strain, 0.9 * c.protocol.back().max_axial_strain);
    EXPECT_LT(rel(fem.peak_axial_stress, mp.peak_axial_stress), 0.01)
        << "3D " << fem.peak_axial_stress << " Pa, 0-D " << mp.peak_axial_stress << " Pa";
    std::printf("sigma3 %.0f MPa: peak 3D %.4g MPa (%lld steps), 0-D %.4g MPa\n", sigma3[i] / 1e6,
                fem.peak_axial_stress / 1e6, static_cast<long long>(fem.steps), mp.peak_axial_stress / 1e6);
  }
  const double k = (peak_3d[1] - peak_3d[0]) / sigma3[1];
  EXPECT_GT(k, 1.0) << "confinement must raise the peak by more than sigma3";
  EXPECT_LT(k, 2.5);
  EXPECT_GT((peak_0d[1] - peak_0d[0]) / sigma3[1], 1.0);
}

// At the same deviator q, a confining pressure of 5 MPa lowers s by mu p, so the secondary rate drops and
// t_f grows. The 3D cylinder agrees with the 0-D driver within 5% on each (backward Euler with this
// test's loose step caps; tests/fem/test_cylinder_creep.cc reaches 1% with tighter ones), and within 2% on
// the effect of confinement, the ratios of t_f and of the rates, where the time-step error cancels.
TEST(fem_CylinderCreep, ConfinementSlowsCreepAndDelaysFailure) {
  const double q = 0.8 * fast_creep_material().reference_ucs;
  Result fem[2], mp[2];
  const double sigma3[2] = {0, 5e6};
  for (int i = 0; i < 2; ++i) {
    const Config c = creep(q, sigma3[i]);
    Recorder a, b;
    fem[i] = run(c, a);
    MaterialPointOptions o;
    o.max_step = 20;
    mp[i] = run_material_point(c, b, o);
    ASSERT_EQ(fem[i].status, RunStatus::Failed) << "sigma3 = " << sigma3[i];
    ASSERT_EQ(mp[i].status, RunStatus::Failed);
    EXPECT_LT(rel(fem[i].time_to_failure, mp[i].time_to_failure), 0.05)
        << "sigma3 " << sigma3[i] << ": 3D " << fem[i].time_to_failure << " s, 0-D " << mp[i].time_to_failure;
    EXPECT_LT(rel(fem[i].secondary_axial_strain_rate, mp[i].secondary_axial_strain_rate), 0.05);
    std::printf("sigma3 %.0f MPa: t_f 3D %.5g s, 0-D %.5g s; secondary axial rate 3D %.4g, 0-D %.4g 1/s\n",
                sigma3[i] / 1e6, fem[i].time_to_failure, mp[i].time_to_failure,
                fem[i].secondary_axial_strain_rate, mp[i].secondary_axial_strain_rate);
  }
  EXPECT_LT(
      rel(fem[1].time_to_failure / fem[0].time_to_failure, mp[1].time_to_failure / mp[0].time_to_failure),
      0.02);
  EXPECT_LT(rel(fem[1].secondary_axial_strain_rate / fem[0].secondary_axial_strain_rate,
                mp[1].secondary_axial_strain_rate / mp[0].secondary_axial_strain_rate),
            0.02);
  EXPECT_GT(fem[1].time_to_failure, 1.5 * fem[0].time_to_failure);
  EXPECT_LT(fem[1].secondary_axial_strain_rate, 0.7 * fem[0].secondary_axial_strain_rate);
  EXPECT_LT(fem[1].secondary_lateral_strain_rate, 0.7 * fem[0].secondary_lateral_strain_rate);
}

// Damage is an internal variable that no stage resets. Hold at 0.8 UCS for half of t_f, unload to 0.3 UCS
// (below the creep threshold), hold 1 h, reload, hold until failure. Primary (Kelvin) creep, which has no
// threshold, is off here so that every inelastic strain is viscoplastic.
// (1) No damage and no strain change over the low hold (solver tolerance); (2) the unload recovers the
// elastic strain with the damaged modulus, (high - low)/((1 - D) E), and the viscoplastic strain stays;
// (3) the times spent at 0.8 UCS add up to the single-stage t_f (Kachanov damage at a fixed stress depends
// only on the time spent there), within the seconds of ramps above the threshold: 1%.
TEST(fem_CylinderCreep, DamagePersistsThroughUnloadAndReload) {
  const double high = 0.8 * fast_creep_material().reference_ucs, low = 0.3 * high / 0.8;
  Config single_config = creep(high, 0);
  single_config.material.primary_viscosity = kInf;
  Recorder single_rec;
  const Result single = run(single_config, single_rec);
  ASSERT_EQ(single.status, RunStatus::Failed);
  const double first_hold = 0.5 * single.time_to_failure, low_hold = 3600;

  Config c = single_config;
  c.protocol = {load_stress(high), hold(first_hold),  unload(low),
                hold(low_hold),    load_stress(high), hold(kInf, 0, true)};
  Recorder rec;
  const Result staged = run(c, rec);
  ASSERT_EQ(staged.status, RunStatus::Failed);

  auto last_of_stage = [&](int stage) {
    HistorySample s;
    for (const auto &x : rec.samples)
      if (x.stage == stage) s = x;
    return s;
  };
  const HistorySample end_hold = last_of_stage(1), end_unload = last_of_stage(2), end_low = last_of_stage(3);
  ASSERT_GT(end_hold.max_damage, 0.01);
  EXPECT_LT(rel(end_unload.max_damage, end_hold.max_damage), 0.01) << "the unload ramp adds little damage";
  EXPECT_DOUBLE_EQ(end_low.max_damage, end_unload.max_damage) << "no damage growth below the threshold";
  EXPECT_LT(std::abs(end_low.axial_strain - end_unload.axial_strain), 1e-6 * end_low.axial_strain)
      << "no creep below the threshold";
  const double E = c.material.youngs_modulus * (1 - end_hold.max_damage);
  EXPECT_LT(rel(end_hold.axial_strain - end_unload.axial_strain, (high - low) / E), 0.01);
  const double inelastic_hold = end_hold.axial_strain - high / E,
               inelastic_low = end_low.axial_strain - low / E;
  EXPECT_GT(inelastic_hold, 1e-5);
  EXPECT_LT(rel(inelastic_low, inelastic_hold), 0.02) << "the viscoplastic strain stays";
  EXPECT_LT(rel(first_hold + staged.time_to_failure, single.time_to_failure), 0.01)
      << "staged: " << first_hold << " + " << staged.time_to_failure << " s, single "
      << single.time_to_failure;
  std::printf(
      "t_f single %.5g s; staged %.5g + %.5g s; D after the first hold %.4f; inelastic strain %.4g "
      "before the unload, %.4g after the low hold\n",
      single.time_to_failure, first_hold, staged.time_to_failure, end_hold.max_damage, inelastic_hold,
      inelastic_low);
}

namespace {
Config elastic_bonded(double nu) {
  Config c;
  c.material = elastic_material();
  c.material.poisson_ratio = nu;
  c.mesh.bonded_ends = true;
  c.mesh.refinements = 1;
  c.solver.min_steps_per_ramp = 1;
  c.solver.max_timestep = 1e6;
  c.solver.initial_timestep = 1e3;
  c.protocol.push_back(load_stress(20e6));
  return c;
}
}  // namespace

// Bonded ends (u_y = u_z = 0 on both ends). With nu = 0 nothing wants to move sideways, so the uniaxial
// closed form holds exactly (within solver tolerance). With nu = 0.29 the ends restrain the lateral
// expansion: the specimen is stiffer than E (by a few per cent at H/D = 2), while at mid-height, one
// diameter from either end, the state is close to uniaxial again (Saint-Venant): lateral strain within 10%
// of -nu sigma/E.
TEST(fem_CylinderElastic, BondedEnds) {
  const double sigma = 20e6, E = elastic_material().youngs_modulus;
  {
    Recorder rec;
    run(elastic_bonded(0), rec);
    const HistorySample &s = rec.samples.back();
    EXPECT_LT(rel(s.axial_strain, sigma / E), 1e-6);
    EXPECT_LT(std::abs(s.lateral_strain), 1e-6 * sigma / E);
  }
  Recorder rec;
  const double nu = 0.29;
  run(elastic_bonded(nu), rec);
  const HistorySample &s = rec.samples.back();
  const double apparent_modulus = sigma / s.axial_strain;
  EXPECT_GT(apparent_modulus, 1.002 * E);
  EXPECT_LT(apparent_modulus, 1.10 * E);
  EXPECT_LT(rel(s.lateral_strain, -nu * sigma / E), 0.1);
  EXPECT_LT(rel(s.axial_stress, sigma), 5e-3);
  std::printf("bonded ends, nu 0.29: apparent modulus %.4f E, lateral strain %.4f of -nu sigma/E\n",
              apparent_modulus / E, s.lateral_strain / (-nu * sigma / E));
}
