// The constitutive law alone: elastic limit, the backward-Euler and trapezoidal equations, and the
// consistent tangent of both against central finite differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "fem/law.h"

using namespace rockcreep::fem;
using dealii::SymmetricTensor;

namespace {

Material creep_material(CreepStressLaw law, bool damage) {
  Material m;
  m.stress_law = law;
  m.creep_rate = 1e-9;
  m.creep_exponent = 3;
  m.stress_sensitivity = 12;
  m.creep_threshold = 10e6;
  m.damage_rate = 1e-6;
  m.damage_exponent = 3;
  m.damage_enabled = damage;
  m.dilatancy = 0.9;
  m.pressure_sensitivity = 0.4;
  return m;
}

// A compressive strain state of roughly 40 MPa axial, 5 MPa lateral (tension positive).
Strain loaded_strain(const ViscoplasticDamageLaw &law) {
  Stress sigma;
  sigma[0][0] = -40e6;
  sigma[1][1] = -5e6;
  sigma[2][2] = -7e6;
  sigma[0][1] = 3e6;
  sigma[1][2] = -1e6;
  return law.elastic_strain(sigma);
}

LawState some_history() {
  LawState s;
  s.viscoplastic_strain[0][0] = -2e-4;
  s.viscoplastic_strain[1][1] = 1.3e-4;
  s.viscoplastic_strain[2][2] = 1.2e-4;
  s.primary_strain[0][0] = -1e-4;
  s.primary_strain[1][1] = 0.6e-4;
  s.primary_strain[2][2] = 0.4e-4;
  s.damage = 0.2;
  return s;
}

double max_abs(const Tangent &t) {
  double m = 0;
  for (unsigned i = 0; i < 3; ++i)
    for (unsigned j = i; j < 3; ++j)
      for (unsigned k = 0; k < 3; ++k)
        for (unsigned l = k; l < 3; ++l) m = std::max(m, std::abs(t[i][j][k][l]));
  return m;
}

// Compares update().tangent with central differences of update().stress, one strain component at a time;
// returns the largest difference over the largest entry of the elastic tangent.
double check_tangent(const ViscoplasticDamageLaw &law, const LawState &old, const Strain &strain, double dt) {
  const LawUpdate u = law.update(old, strain, dt);
  EXPECT_TRUE(u.converged);
  const double scale = max_abs(law.elastic_tangent());
  const double h = 1e-7 * std::sqrt(strain * strain);
  double worst = 0;
  for (unsigned k = 0; k < 3; ++k)
    for (unsigned l = k; l < 3; ++l) {
      Strain dp = strain, dm = strain;
      dp[k][l] += h;  // symmetric storage: this moves (k,l) and (l,k) together
      dm[k][l] -= h;
      const Stress fd = (law.update(old, dp, dt).stress - law.update(old, dm, dt).stress) / (2 * h);
      const double factor = k == l ? 1.0 : 0.5;  // d sigma / d eps_kl with eps_kl = eps_lk both moved
      for (unsigned i = 0; i < 3; ++i)
        for (unsigned j = i; j < 3; ++j) {
          EXPECT_NEAR(u.tangent[i][j][k][l], factor * fd[i][j], 2e-6 * scale)
              << "component " << i << j << k << l;
          worst = std::max(worst, std::abs(u.tangent[i][j][k][l] - factor * fd[i][j]) / scale);
        }
    }
  return worst;
}

// A state with flow, Kelvin strain, damage and the rates the law had there: the end of a trapezoidal step
// of 600 s from some_history() at 98% of loaded_strain().
LawState state_with_rates(const ViscoplasticDamageLaw &law) {
  const LawUpdate u = law.update(some_history(), 0.98 * loaded_strain(law), 600);
  EXPECT_TRUE(u.converged);
  return u.state;
}

}  // namespace

TEST(fem_Law, InstantaneousResponseIsLinearElastic) {
  const ViscoplasticDamageLaw law(creep_material(CreepStressLaw::Exponential, true));
  const Strain eps = loaded_strain(law);
  const LawUpdate u = law.update(LawState(), eps, 0.0);
  const Stress expected = law.elastic_tangent() * eps;
  EXPECT_LT((u.stress - expected).norm(), 1e-9 * expected.norm());
  EXPECT_LT((u.tangent - law.elastic_tangent()).norm(), 1e-9 * law.elastic_tangent().norm());
  EXPECT_EQ(u.viscoplastic_increment, 0);
  EXPECT_TRUE(u.symmetric);
}

TEST(fem_Law, BackwardEulerEquationsHold) {
  const ViscoplasticDamageLaw law(creep_material(CreepStressLaw::Exponential, true));
  const LawState old = some_history();
  const Strain eps = loaded_strain(law);
  const double dt = 3600;
  const LawUpdate u = law.update(old, eps, dt);
  ASSERT_TRUE(u.converged);
  EXPECT_GT(u.viscoplastic_increment, 1e-6);
  EXPECT_GT(u.damage_increment, 0);
  // Effective stress from the elastic strain; the end-of-step rates reproduce the increments.
  const Stress sigma_eff =
      law.elastic_tangent() * (eps - u.state.viscoplastic_strain - u.state.primary_strain);
  EXPECT_LT((u.stress - (1 - u.state.damage) * sigma_eff).norm(), 1e-8 * u.stress.norm());
  const LawRates r = law.rates(sigma_eff, u.state);
  EXPECT_LT((u.state.viscoplastic_strain - old.viscoplastic_strain - dt * r.viscoplastic_strain).norm(),
            1e-9 * u.viscoplastic_increment);
  EXPECT_LT((u.state.primary_strain - old.primary_strain - dt * r.primary_strain).norm(),
            1e-9 * (u.state.primary_strain - old.primary_strain).norm());
  // Dilatancy: the volumetric viscoplastic increment is beta times the multiplier.
  EXPECT_NEAR(dealii::trace(u.state.viscoplastic_strain - old.viscoplastic_strain),
              law.material().dilatancy * u.viscoplastic_increment, 1e-12);
}

TEST(fem_Law, NoCreepBelowThreshold) {
  Material m = creep_material(CreepStressLaw::Power, true);
  m.creep_threshold = 60e6;
  const ViscoplasticDamageLaw law(m);
  const LawUpdate u = law.update(LawState(), loaded_strain(law), 1e6);
  EXPECT_EQ(u.viscoplastic_increment, 0);
  EXPECT_EQ(u.damage_increment, 0);
}

TEST(fem_Law, ConfinementLowersTheEquivalentStress) {
  const ViscoplasticDamageLaw law(creep_material(CreepStressLaw::Power, false));
  Stress a, b;
  a[0][0] = -40e6;
  b = a;
  b[1][1] = b[2][2] = -10e6;
  b[0][0] = -50e6;  // same deviator, 10 MPa more pressure
  EXPECT_LT(law.equivalent_stress(b), law.equivalent_stress(a));
  EXPECT_NEAR(law.equivalent_stress(a) - law.equivalent_stress(b), 0.4 * 10e6, 1e-3);
}

TEST(fem_Law, ConsistentTangentMatchesFiniteDifferences) {
  for (auto stress_law : {CreepStressLaw::Exponential, CreepStressLaw::Power})
    for (bool damage : {false, true})
      for (double dt : {0.0, 10.0, 3600.0, 1e5}) {
        SCOPED_TRACE(testing::Message() << "law " << int(stress_law) << " damage " << damage << " dt " << dt);
        const ViscoplasticDamageLaw law(creep_material(stress_law, damage));
        check_tangent(law, some_history(), loaded_strain(law), dt);
        check_tangent(law, LawState(), loaded_strain(law), dt);
      }
}

TEST(fem_Law, CriticalDamageIsReportedAsFailure) {
  Material m = creep_material(CreepStressLaw::Exponential, true);
  m.damage_rate = 1e-3;
  m.creep_rate = 0;  // no relaxation: the stress stays high over the step
  const ViscoplasticDamageLaw law(m);
  const LawUpdate u = law.update(some_history(), loaded_strain(law), 1e6);
  EXPECT_TRUE(u.failed);
  EXPECT_DOUBLE_EQ(u.state.damage, m.critical_damage);
}

// The trapezoidal step (fem/LAW.md §3a): each increment is dt/2 (rate at the start + rate at the end), the
// rates at the end being those of the continuous law at the end state, and damage integrates the mean
// drive exactly in D.
TEST(fem_Law, TrapezoidalEquationsHold) {
  const Material m = creep_material(CreepStressLaw::Exponential, true);
  const ViscoplasticDamageLaw law(m, TimeIntegration::Trapezoidal);
  const LawState old = state_with_rates(law);
  ASSERT_GT(old.multiplier_rate, 0);
  ASSERT_GT(old.damage_drive, 0);
  ASSERT_GT(old.primary_rate.norm(), 0);
  const Strain eps = loaded_strain(law);
  const double dt = 3600;
  const LawUpdate u = law.update(old, eps, dt);
  ASSERT_TRUE(u.converged);
  const Stress sigma_eff =
      law.elastic_tangent() * (eps - u.state.viscoplastic_strain - u.state.primary_strain);
  EXPECT_LT((u.stress - (1 - u.state.damage) * sigma_eff).norm(), 1e-8 * u.stress.norm());
  // The stored end rates are the continuous law's at the end state.
  const LawRates r = law.rates(sigma_eff, u.state);
  EXPECT_LT((u.state.viscoplastic_rate - r.viscoplastic_strain).norm(), 1e-9 * r.viscoplastic_strain.norm());
  EXPECT_LT((u.state.primary_rate - r.primary_strain).norm(), 1e-9 * r.primary_strain.norm());
  EXPECT_NEAR(u.state.multiplier_rate, r.accumulated_viscoplastic_strain, 1e-9 * u.state.multiplier_rate);
  EXPECT_NEAR(u.state.damage_drive, law.damage_drive(law.equivalent_stress(sigma_eff)),
              1e-12 * u.state.damage_drive);
  // Trapezoidal increments.
  const Strain dvp = u.state.viscoplastic_strain - old.viscoplastic_strain;
  EXPECT_LT((dvp - dt / 2 * (old.viscoplastic_rate + u.state.viscoplastic_rate)).norm(), 1e-9 * dvp.norm());
  const Strain dk = u.state.primary_strain - old.primary_strain;
  EXPECT_LT((dk - dt / 2 * (old.primary_rate + u.state.primary_rate)).norm(), 1e-9 * dk.norm());
  EXPECT_NEAR(u.viscoplastic_increment, dt / 2 * (old.multiplier_rate + u.state.multiplier_rate),
              1e-9 * u.viscoplastic_increment);
  const double k1 = m.damage_power + 1;
  EXPECT_NEAR(std::pow(1 - u.state.damage, k1),
              std::pow(1 - old.damage, k1) - k1 * dt / 2 * (old.damage_drive + u.state.damage_drive), 1e-12);
  // It differs from the backward-Euler step from the same state (which ignores the start rates).
  const LawUpdate be = ViscoplasticDamageLaw(m).update(old, eps, dt);
  EXPECT_GT(std::abs(be.viscoplastic_increment - u.viscoplastic_increment), 1e-3 * u.viscoplastic_increment);
}

// The trapezoidal tangent against central differences (step 1e-7 of the strain): the largest difference
// over the largest elastic entry is <= 1e-5 (and every entry within 2e-6 of it, as for backward Euler).
TEST(fem_Law, TrapezoidalTangentMatchesFiniteDifferences) {
  double worst = 0;
  for (auto stress_law : {CreepStressLaw::Exponential, CreepStressLaw::Power})
    for (bool damage : {false, true})
      for (double dt : {0.0, 10.0, 3600.0, 1e5}) {
        SCOPED_TRACE(testing::Message() << "law " << int(stress_law) << " damage " << damage << " dt " << dt);
        const ViscoplasticDamageLaw law(creep_material(stress_law, damage), TimeIntegration::Trapezoidal);
        worst = std::max(worst, check_tangent(law, state_with_rates(law), loaded_strain(law), dt));
        worst = std::max(worst, check_tangent(law, LawState(), loaded_strain(law), dt));
      }
  EXPECT_LE(worst, 1e-5);
  RecordProperty("worst_relative_tangent_error", std::to_string(worst));
  std::printf("trapezoidal tangent: largest |T - FD| / max|C| = %.3g\n", worst);
}
