// The 0-D ARKODE driver against closed forms: secondary creep (power and exponential, damage off), the
// Kelvin primary creep, and the time to failure of pure Kachanov-Rabotnov damage.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fem/material_point.h"
#include "fem_test_util.h"

using namespace rockcreep::fem;
using namespace rockcreep::fem::testing;

namespace {
// Fast ramp (30 ms) so that creep during loading is negligible, then a hold.
Config creep_config(CreepStressLaw law) {
  Config c;
  c.material = elastic_material();
  c.material.stress_law = law;
  c.material.creep_rate = 1e-10;
  c.material.creep_exponent = 3;
  c.material.stress_sensitivity = 8;
  c.material.creep_threshold = 10e6;
  c.material.pressure_sensitivity = 0.6;
  c.material.dilatancy = 0.9;
  c.protocol.push_back(load_stress(30e6, 0, 1e9));
  c.protocol.push_back(hold(1e5));
  return c;
}

HistorySample at_time(const std::vector<HistorySample> &h, double t) {
  for (const auto &s : h)
    if (std::abs(s.time - t) < 1e-9 * std::max(1.0, t)) return s;
  ADD_FAILURE() << "no sample at t = " << t;
  return {};
}
}  // namespace

// Norton/exponential steady creep at constant stress: axial rate gamma_dot (1 - beta/3), lateral
// dilation rate gamma_dot (1/2 + beta/3), with gamma_dot = phi(s), s = sigma (1 - mu/3).
TEST(fem_MaterialPoint, SecondaryCreepMatchesClosedForm) {
  for (auto law : {CreepStressLaw::Power, CreepStressLaw::Exponential}) {
    Config c = creep_config(law);
    Recorder rec;
    const Result r = run_material_point(c, rec);
    EXPECT_EQ(r.status, RunStatus::Completed);
    const Material &m = c.material;
    const double sigma = 30e6, s = sigma * (1 - m.pressure_sensitivity / 3);
    const double x = (s - m.creep_threshold) / m.reference_ucs;
    const double gamma_dot = law == CreepStressLaw::Power
                                 ? m.creep_rate * std::pow(x, m.creep_exponent)
                                 : m.creep_rate * std::expm1(m.stress_sensitivity * x);
    const double t_load = sigma / 1e9, T = 1e5;
    const HistorySample a = at_time(rec.samples, t_load), b = rec.samples.back();
    ASSERT_NEAR(b.time, t_load + T, 1e-6);
    const double beta = m.dilatancy;
    EXPECT_LT(rel(b.axial_strain - a.axial_strain, gamma_dot * (1 - beta / 3) * T), 1e-6);
    EXPECT_LT(rel(b.lateral_strain - a.lateral_strain, -gamma_dot * (0.5 + beta / 3) * T), 1e-6);
    EXPECT_LT(rel(a.axial_strain, sigma / m.youngs_modulus), 1e-4);
    EXPECT_LT(rel(r.secondary_axial_strain_rate, gamma_dot * (1 - beta / 3)), 1e-6);
    // Dilatancy: lateral rate exceeds axial rate for beta > 3/4.
    EXPECT_GT(r.secondary_lateral_strain_rate, r.secondary_axial_strain_rate);
  }
}

// Kelvin element: axial primary strain sigma/E_K (1 - exp(-E_K t / eta)), decelerating.
TEST(fem_MaterialPoint, PrimaryCreepMatchesKelvinSolution) {
  Config c;
  c.material = elastic_material();
  c.material.primary_modulus = 60e9;
  c.material.primary_viscosity = 1e15;
  c.protocol.push_back(load_stress(30e6, 0, 1e9));
  c.protocol.push_back(hold(5e4));
  Recorder rec;
  run_material_point(c, rec);
  const double t_load = 0.03, tau = 1e15 / 60e9;
  const HistorySample a = at_time(rec.samples, t_load);
  for (const auto &s : rec.samples) {
    if (s.time <= t_load) continue;
    const double expected = 30e6 / 60e9 * (1 - std::exp(-(s.time - t_load) / tau));
    EXPECT_NEAR(s.axial_strain - a.axial_strain, expected, 1e-6 * 30e6 / 60e9);
  }
}

// Damage alone with threshold 0 and mu = 0: dD/dt = A (sigma/sigma_ref)^m (1 - D)^-(m + k), so
// t_f = [1 - (1 - D_c)^(m+k+1)] / ((m + k + 1) A (sigma/sigma_ref)^m).
TEST(fem_MaterialPoint, DamageTimeToFailureMatchesClosedForm) {
  Config c;
  c.material = elastic_material();
  c.material.damage_enabled = true;
  c.material.creep_threshold = 0;
  c.material.pressure_sensitivity = 0;
  c.material.damage_rate = 1e-6;
  c.material.damage_exponent = 4;
  c.material.damage_power = 2;
  // The closed form is the time to D = D_c: the runaway-rate criterion (the elastic strain grows as
  // 1/(1 - D)) must not end the hold first.
  c.solver.failure_strain_rate = 1;
  c.protocol.push_back(load_stress(33e6, 0, 1e9));
  c.protocol.push_back(hold(std::numeric_limits<double>::infinity(), 0, true));
  Recorder rec;
  const Result r = run_material_point(c, rec);
  ASSERT_EQ(r.status, RunStatus::Failed);
  const Material &m = c.material;
  const double n = m.damage_exponent + m.damage_power + 1;
  const double B = m.damage_rate * std::pow(33e6 / m.reference_ucs, m.damage_exponent);
  const double t_f = (1 - std::pow(1 - m.critical_damage, n)) / (n * B);
  EXPECT_LT(rel(r.time_to_failure, t_f), 1e-5) << r.time_to_failure << " vs " << t_f;
}

// The hold ends when the axial creep rate runs away past solver.failure_strain_rate (LAW.md §2). Tertiary
// creep accelerates so steeply at the end that the default 1e-5 1/s gives nearly the t_f of a criterion ten
// times higher and of the critical damage, at the stress levels of the validation cases. Measured:
// 70%: 719,845 / 719,927 / 719,947 s (1e-5, 1e-4 1/s, D = D_c); 80%: 47,836 / 47,944 / 47,971 s;
// 90%: 10,192 / 10,332 / 10,370 s (-1.7%: there the secondary rate, 1.1e-7 1/s, is only 90x below 1e-5).
TEST(fem_MaterialPoint, TimeToFailureHardlyDependsOnTheRunawayRate) {
  for (const double level : {0.7, 0.8, 0.9}) {
    double tf[3];
    const double rates[3] = {1e-5, 1e-4, 1e3};  // 1e3: only D = D_c ends the hold
    for (int k = 0; k < 3; ++k) {
      Config c;
      c.material = seed_fit_material();
      c.solver.failure_strain_rate = rates[k];
      c.protocol.push_back(load_stress(level * 44.31e6));
      c.protocol.push_back(hold(std::numeric_limits<double>::infinity(), 0, true));
      Recorder rec;
      const Result r = run_material_point(c, rec);
      ASSERT_EQ(r.status, RunStatus::Failed) << level;
      tf[k] = r.time_to_failure;
    }
    std::printf("%.0f%% UCS: t_f %.6g / %.6g s at 1e-5 / 1e-4 1/s, %.6g s at D = D_c\n", 100 * level, tf[0],
                tf[1], tf[2]);
    EXPECT_LT(tf[0], tf[1]) << level;  // a lower runaway rate is reached earlier
    EXPECT_LT(tf[1], tf[2]) << level;
    EXPECT_LT(rel(tf[0], tf[2]), level < 0.85 ? 0.005 : 0.02) << level;
    EXPECT_LT(rel(tf[1], tf[2]), 0.005) << level;
  }
}

TEST(fem_MaterialPoint, BelowThresholdTheHoldIsStable) {
  Config c = creep_config(CreepStressLaw::Power);
  c.material.creep_threshold = 40e6;
  c.material.damage_enabled = true;
  c.protocol[1] = hold(std::numeric_limits<double>::infinity(), 0, true);
  Recorder rec;
  const Result r = run_material_point(c, rec);
  EXPECT_EQ(r.status, RunStatus::Stable);
}
