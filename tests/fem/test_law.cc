// The constitutive law alone: elastic limit, the backward-Euler equations, and the consistent tangent
// against central finite differences.
#include <gtest/gtest.h>

#include <cmath>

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

// Compares update().tangent with central differences of update().stress, one strain component at a time.
void check_tangent(const ViscoplasticDamageLaw &law, const LawState &old, const Strain &strain, double dt) {
  const LawUpdate u = law.update(old, strain, dt);
  ASSERT_TRUE(u.converged);
  const double scale = max_abs(law.elastic_tangent());
  const double h = 1e-7 * std::sqrt(strain * strain);
  for (unsigned k = 0; k < 3; ++k)
    for (unsigned l = k; l < 3; ++l) {
      Strain dp = strain, dm = strain;
      dp[k][l] += h;  // symmetric storage: this moves (k,l) and (l,k) together
      dm[k][l] -= h;
      const Stress fd = (law.update(old, dp, dt).stress - law.update(old, dm, dt).stress) / (2 * h);
      const double factor = k == l ? 1.0 : 0.5;  // d sigma / d eps_kl with eps_kl = eps_lk both moved
      for (unsigned i = 0; i < 3; ++i)
        for (unsigned j = i; j < 3; ++j)
          EXPECT_NEAR(u.tangent[i][j][k][l], factor * fd[i][j], 2e-6 * scale)
              << "component " << i << j << k << l;
    }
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
