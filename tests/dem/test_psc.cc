// Parallel-bonded stress corrosion: the law (seed Eq. 5), force/moment scaling, and a bonded pair under
// constant tension breaking at the time the integral of Eq. 5 gives.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "dem/creep.h"
#include "dem/creep_rates.h"
#include "dem/engine.h"
#include "dem/psc.h"

using namespace rockcreep::dem;

namespace {
constexpr double kPi = 3.14159265358979323846;

BondState loaded_bond(double radius, double fn, Vec3 fs = {}, double mt = 0, Vec3 mb = {}) {
  BondState s;
  s.radius = s.radius0 = radius;
  s.normal_force = fn;
  s.shear_force = fs;
  s.twist_moment = mt;
  s.bend_moment = mb;
  return s;
}
}  // namespace

TEST(PscLaw, RateFollowsEq5AndVanishesBelowActivation) {
  PscParams p;
  EXPECT_EQ(psc_radius_rate(p, 0.99 * p.activation_stress), 0.0);
  EXPECT_EQ(psc_radius_rate(p, -50e6), 0.0);
  const double sigma = 0.7 * p.tensile_strength;
  EXPECT_DOUBLE_EQ(psc_radius_rate(p, sigma), 0.5 * p.beta1 * std::exp(p.beta2 * 0.7));
}

TEST(PscLaw, BondBelowActivationNeverCorrodes) {
  PscParams p;
  const double r = 2e-3, area = kPi * r * r;
  BondState s = loaded_bond(r, 0.9 * p.activation_stress * area);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(psc_corrode(p, s, 1e9), PscOutcome::Intact);
  EXPECT_EQ(s.radius, r);
  EXPECT_EQ(s.normal_force, 0.9 * p.activation_stress * area);
  EXPECT_TRUE(std::isinf(psc_time_to_failure(p, s)));
}

TEST(PscLaw, ForcesScaleWithSquareAndMomentsWithFourthPowerOfRadius) {
  PscParams p;
  const double r = 2e-3, area = kPi * r * r;
  BondState s = loaded_bond(r, 0.6 * p.tensile_strength * area, {1.0, -2.0, 0.0}, 3e-4, {0.0, 0.0, 2e-4});
  const BondState before = s;
  const double sigma = bond_stress(s).sigma;
  const double dt = 1e5;
  ASSERT_EQ(psc_corrode(p, s, dt), PscOutcome::Intact);
  const double r_new = r - psc_radius_rate(p, sigma) * dt;
  EXPECT_NEAR(s.radius, r_new, 1e-15);
  const double q = r_new / r;
  EXPECT_NEAR(s.normal_force, before.normal_force * q * q, 1e-12 * before.normal_force);
  EXPECT_NEAR(s.shear_force.y, before.shear_force.y * q * q, 1e-12);
  EXPECT_NEAR(s.twist_moment, before.twist_moment * std::pow(q, 4), 1e-16);
  EXPECT_NEAR(s.bend_moment.z, before.bend_moment.z * std::pow(q, 4), 1e-16);
  EXPECT_LT(q, 1.0);
}

TEST(PscLaw, BreaksBelowOnePercentOfItsRadius) {
  PscParams p;
  const double r = 2e-3, area = kPi * r * r;
  BondState s = loaded_bond(r, 0.5 * p.tensile_strength * area);
  const double rate = psc_radius_rate(p, 0.5 * p.tensile_strength);
  EXPECT_EQ(psc_corrode(p, s, 0.98 * r / rate), PscOutcome::Intact);
  EXPECT_EQ(psc_corrode(p, s, 0.02 * r / rate), PscOutcome::Broken);
}

TEST(PscLaw, TimeToFailureWithForcesHeldFixed) {
  // Pure tension F: sigma(R) = F/(pi R^2) meets sigma_c at R* = sqrt(F/(pi sigma_c)); at the current rate
  // the radius gets there after (R - R*)/rate.
  PscParams p;
  const double r = 2e-3, f = 0.7 * p.tensile_strength * kPi * r * r;
  const BondState s = loaded_bond(r, f);
  const double rstar = std::sqrt(f / (kPi * p.tensile_strength));
  const double expected = (r - rstar) / psc_radius_rate(p, 0.7 * p.tensile_strength);
  EXPECT_NEAR(psc_time_to_failure(p, s), expected, 1e-9 * expected);
}

namespace {
// Eq. 5 integrated over a bond of radius r under a constant tensile force f, whose stress f/(pi R^2)
// rises as it thins: t_f = int_{R*}^{r} dR / (beta1/2 exp(beta2 f/(pi R^2 sigma_c))), R* where the stress
// meets sigma_c; Simpson's rule on R.
double eq5_time_to_failure(const PscParams &p, double f, double r) {
  const double rstar = std::sqrt(f / (kPi * p.tensile_strength));
  const int n = 20000;
  double integral = 0;
  for (int i = 0; i <= n; ++i) {
    const double R = rstar + (r - rstar) * i / n;
    const double rate = 0.5 * p.beta1 * std::exp(p.beta2 * f / (kPi * R * R) / p.tensile_strength);
    integral += (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2)) / rate;
  }
  return integral * (r - rstar) / (3.0 * n);
}

// Two bonded balls of 2 mm pulled apart by a constant force F = 0.7 sigma_c pi r^2; tf: their time to
// failure, the Eq. 5 integral (eq5_time_to_failure).
struct TensionPair {
  Engine engine;
  PscParams p;
  double tf;
};
TensionPair tension_pair() {
  Material m;
  Solver sol;
  sol.threads = 1;
  Engine e(m, sol);
  e.walls().bottom.active = e.walls().top.active = e.walls().lateral.active = false;
  const double r = 2e-3;
  e.add_ball({0, 0, 0}, r, 0);
  e.add_ball({2 * r, 0, 0}, r, 1);
  EXPECT_EQ(e.install_bonds(1e-12), 1);
  const PscParams p = psc_params(m);
  const double f = 0.7 * p.tensile_strength * kPi * r * r;
  e.external_forces = {{0, {-f, 0, 0}}, {1, {f, 0, 0}}};
  e.choose_timestep();
  return {std::move(e), p, eq5_time_to_failure(p, f, r)};
}

// The tension pair held with fixed creep steps of t_f/n, its bond corroding at fixed stress or along its
// stress path.
struct PairRun {
  double crack_time = -1, tf = 0;
  CrackMode mode = CrackMode::Shear;
  CreepOutcome out;
};
PairRun run_tension_pair(int n, bool stress_path) {
  TensionPair pair = tension_pair();
  Engine &e = pair.engine;
  const PscParams &p = pair.p;
  PairRun run;
  e.on_crack = [&](const Crack &c) {
    if (run.crack_time < 0) run.crack_time = c.creep_time, run.mode = c.mode;
  };
  run.tf = pair.tf;
  CreepControl c;
  c.scheme = creep_scheme("fast");  // equilibrium checked often: a pair settles in a few hundred steps
  c.scheme.stress_path = stress_path;
  c.equilibrium_ratio = 1e-6;
  c.max_equilibrium_steps = 5000;
  c.duration = 10 * run.tf;
  c.fixed_step = run.tf / n;
  run.out = run_hold(e, p, c, {});
  return run;
}
}  // namespace

TEST(PscCreep, HoldRunsOnItsSchemesServoSpeedupAndGivesThePreviousOneBack) {
  Material m;
  Solver sol;
  sol.threads = 1;
  Engine e(m, sol);
  e.walls().bottom.active = e.walls().top.active = e.walls().lateral.active = false;
  e.add_ball({0, 0, 0}, 2e-3, 0);
  e.add_ball({4e-3, 0, 0}, 2e-3, 1);
  ASSERT_EQ(e.install_bonds(1e-12), 1);
  e.choose_timestep();
  e.set_servo_speedup(1.25);
  CreepControl c;
  c.scheme = creep_scheme("rapid");
  ASSERT_GT(c.scheme.servo_speedup, 1.0);
  c.duration = 0;  // one equilibration, then the hold is over
  double during = 0;
  CreepHooks hooks;
  hooks.after_equilibrium = [&] { during = e.servo_speedup(); };
  const CreepOutcome out = run_hold(e, psc_params(m), c, hooks);
  EXPECT_EQ(out.status, RunStatus::Completed);
  EXPECT_EQ(during, c.scheme.servo_speedup);
  EXPECT_EQ(e.servo_speedup(), 1.25);
  EXPECT_EQ(creep_scheme("reference").servo_speedup, 1.0) << "the reference keeps Solver::servo_max_velocity";
}

namespace {
// `pairs` bonded pairs of balls far apart along y, each pulled apart along x by +-`load` x the bond's
// tensile strength times its section: above 1 the bonds break at once and the halves fly apart, so
// equilibrium is never regained; below it each pair settles.
Engine pulled_pairs(const Material &m, int pairs, double load) {
  Solver sol;
  sol.threads = 1;
  Engine e(m, sol);
  e.walls().bottom.active = e.walls().top.active = e.walls().lateral.active = false;
  const double r = 2e-3;
  for (int k = 0; k < pairs; ++k) {
    e.add_ball({0, 10 * r * k, 0}, r, 2 * k);
    e.add_ball({2 * r, 10 * r * k, 0}, r, 2 * k + 1);
  }
  EXPECT_EQ(e.install_bonds(1e-12), pairs);
  const double f = load * psc_params(m).tensile_strength * kPi * r * r;
  for (int k = 0; k < pairs; ++k) {
    e.external_forces.push_back({2 * k, {-f, 0, 0}});
    e.external_forces.push_back({2 * k + 1, {f, 0, 0}});
  }
  e.choose_timestep();
  return e;
}
}  // namespace

TEST(PscCreep, EquilibrationWithACrackLimitNothingReachesCyclesAsWithout) {
  // A crack limit that no break exceeds leaves Engine::equilibrate's cycles exactly as they are.
  Material m;
  Engine a = pulled_pairs(m, 3, 0.5), b = pulled_pairs(m, 3, 0.5), c = pulled_pairs(m, 3, 0.5);
  ASSERT_TRUE(a.equilibrate(1e-6, 20000, 5, 10));
  ASSERT_TRUE(b.equilibrate(1e-6, 20000, 5, 10, 3));
  ASSERT_TRUE(c.equilibrate(1e-6, 20000, 5, 10, 0));
  EXPECT_GT(a.steps(), 10);
  EXPECT_EQ(b.steps(), a.steps());
  EXPECT_EQ(c.steps(), a.steps());
  EXPECT_EQ(a.crack_count(), 0);
  for (std::size_t i = 0; i < a.balls().x.size(); ++i) {
    EXPECT_EQ(b.balls().x[i].x, a.balls().x[i].x);
    EXPECT_EQ(c.balls().x[i].x, a.balls().x[i].x);
  }
}

TEST(PscCreep, EquilibrationThatBreaksMoreBondsThanItsLimitHasLostEquilibrium) {
  // Four pairs pulled apart at 3x their strength break in the first steps; the halves fly apart.
  Material m;
  Engine a = pulled_pairs(m, 4, 3.0), b = pulled_pairs(m, 4, 3.0), c = pulled_pairs(m, 4, 3.0);
  EXPECT_FALSE(a.equilibrate(1e-3, 2000, 5, 10));
  EXPECT_EQ(a.steps(), 2000) << "without a crack limit: the whole budget";
  EXPECT_EQ(a.crack_count(), 4);
  EXPECT_FALSE(b.equilibrate(1e-3, 2000, 5, 10, 3));
  EXPECT_EQ(b.crack_count(), 4);
  EXPECT_LE(b.steps(), 10 + 5 * 20) << "lost at the first check after the fourth break";
  EXPECT_FALSE(c.equilibrate(1e-3, 2000, 5, 10, 4));
  EXPECT_EQ(c.steps(), 2000) << "four breaks do not exceed a limit of four";
}

TEST(PscCreep, RunawayCascadeFailsTheHoldAndItsCollapseRunsOnTheCollapseServoSpeedup) {
  Material m;
  Engine e = pulled_pairs(m, 4, 3.0);
  CreepControl c;
  c.scheme = creep_scheme("rapid");
  ASSERT_GT(c.scheme.runaway_fraction, 0.0);
  ASSERT_GT(c.scheme.collapse_servo_speedup, c.scheme.servo_speedup);
  c.scheme.equalise_masses = false;
  c.scheme.runaway_fraction = 0.5;  // more than 2 of the 4 bonds
  c.duration = 1e9;
  c.until_failure = true;
  double during = 0;
  CreepHooks hooks;
  hooks.after_equilibrium = [&] { during = e.servo_speedup(); };
  std::string message;
  hooks.log = [&](const std::string &s) { message = s; };
  const CreepOutcome out = run_hold(e, psc_params(m), c, hooks);
  EXPECT_EQ(out.status, RunStatus::Failed);
  EXPECT_TRUE(out.runaway);
  EXPECT_EQ(out.time_to_failure, 0.0) << "lost in the hold's first equilibration";
  EXPECT_EQ(e.crack_count(), 4);
  // The failing equilibration ended at its first check after the breaks; the collapse then stopped at
  // its first chunk, which added no crack.
  EXPECT_LT(out.mechanical_steps, c.scheme.failure_steps);
  EXPECT_LE(out.mechanical_steps, 10 + 5 * 20 + c.scheme.collapse_chunk);
  EXPECT_EQ(during, c.scheme.collapse_servo_speedup);
  EXPECT_EQ(e.servo_speedup(), 1.0) << "given back at the hold's end";
  EXPECT_NE(message.find("runaway cascade"), std::string::npos) << message;

  // Without the runaway rule the same hold cycles its whole failure budget first.
  Engine f = pulled_pairs(m, 4, 3.0);
  c.scheme.runaway_fraction = 0;
  c.scheme.failure_steps = 1000;  // the flying halves spread the neighbour grid: keep the test short
  const CreepOutcome slow = run_hold(f, psc_params(m), c, {});
  EXPECT_EQ(slow.status, RunStatus::Failed);
  EXPECT_FALSE(slow.runaway);
  EXPECT_GE(slow.mechanical_steps, c.scheme.failure_steps);
}

TEST(PscCreep, PairUnderConstantTensionBreaksAtTheIntegralOfEq5) {
  // At fixed stress within a step the error is first order in the step: 1000 steps to failure.
  const PairRun run = run_tension_pair(1000, false);
  ASSERT_GT(run.crack_time, 0.0);
  EXPECT_EQ(run.mode, CrackMode::Tensile);
  EXPECT_NEAR(run.crack_time, run.tf, 0.01 * run.tf) << "t_f from Eq. 5: " << run.tf << " s";
  RecordProperty("relative_error", std::to_string(run.crack_time / run.tf - 1));
  std::printf("pair under constant tension: t_f %.6g s (Eq. 5 integral %.6g s), %lld creep steps\n",
              run.crack_time, run.tf, static_cast<long long>(run.out.creep_steps));
  EXPECT_EQ(run.out.status, RunStatus::Failed);  // the pair flies apart: equilibrium is never regained
}

TEST(PscLaw, StressExponentIsWhatTheLastCreepStepShowed) {
  // The bond's stress went from creep_sigma to sigma while its radius went from creep_radius to R:
  // gamma = ln(sigma / creep_sigma) / ln((creep_radius / R)^2), within [0, 1]; 0 without a record.
  PscParams p;
  const double r0 = 2e-3, r = 1.8e-3, s0 = 30e6;
  BondState s = loaded_bond(r, 0);
  EXPECT_EQ(psc_stress_exponent(s, 40e6), 0.0) << "no record";
  s.creep_sigma = s0, s.creep_radius = r0;
  const double a = (r0 / r) * (r0 / r);
  EXPECT_NEAR(psc_stress_exponent(s, s0 * std::pow(a, 0.6)), 0.6, 1e-12);
  EXPECT_EQ(psc_stress_exponent(s, 0.9 * s0), 0.0) << "stress fell: held";
  EXPECT_EQ(psc_stress_exponent(s, s0 * a * a), 1.0) << "more than the force held gives: capped";
  // Along the path of gamma = 1 (force held) the time to meet sigma_c is Eq. 5's integral with the stress
  // F / (pi R^2), and a path of gamma = 0 corrodes as psc_corrode does.
  const double f = 0.7 * p.tensile_strength * kPi * r * r;
  BondState held = loaded_bond(r, f);
  held.creep_sigma = 0.7 * p.tensile_strength / a, held.creep_radius = r0;  // shows gamma = 1
  ASSERT_NEAR(psc_stress_exponent(held, 0.7 * p.tensile_strength), 1.0, 1e-12);
  const double rstar = std::sqrt(f / (kPi * p.tensile_strength));
  const double integral = eq5_time_to_failure(p, f, r);
  const double t_path = psc_time_along_path(p, held, r - rstar);
  EXPECT_NEAR(t_path, integral, 0.05 * integral);
  const double t_fixed_force = psc_time_to_failure(p, held);  // at the present rate all the way
  EXPECT_GT(t_fixed_force, 3 * integral);
  std::printf(
      "time to sigma_c under a held force: Eq. 5 integral %.5g s, stress path %.5g s, present rate %.5g s\n",
      integral, t_path, t_fixed_force);
  BondState plain = loaded_bond(r, f), path = loaded_bond(r, f);
  ASSERT_EQ(psc_corrode(p, plain, 0.1 * t_fixed_force), PscOutcome::Intact);
  ASSERT_EQ(psc_corrode_along_path(p, path, 0.1 * t_fixed_force), PscOutcome::Intact);
  EXPECT_NEAR(path.radius, plain.radius, 1e-15 * r);
  EXPECT_NEAR(path.normal_force, plain.normal_force, 1e-14 * f);
  EXPECT_EQ(path.creep_radius, r) << "the record of this step";
  EXPECT_EQ(path.creep_sigma, 0.7 * p.tensile_strength);
}

TEST(PscCreep, StressPathFollowsThePairsRisingStressInFewSteps) {
  // Under a constant force the bond's stress rises as 1/area: corrosion at fixed stress lags it (first
  // order in the step), the stress path (gamma = 1, learnt from the pair's own first step) follows it.
  const PairRun a = run_tension_pair(10, false), b = run_tension_pair(10, true);
  ASSERT_GT(a.crack_time, 0.0);
  ASSERT_GT(b.crack_time, 0.0);
  const double fixed = a.crack_time / a.tf, path = b.crack_time / b.tf;
  std::printf("t_f / Eq. 5 integral with 10 creep steps to failure: fixed stress %.4f, stress path %.4f\n",
              fixed, path);
  EXPECT_GT(fixed, 1.05);
  EXPECT_LT(std::fabs(path - 1.0), 0.2 * std::fabs(fixed - 1.0));
}

TEST(PscCreep, RapidPutsTheFailureAtTheMiddleOfTheStepAfterWhichEquilibriumWasLost) {
  // The tension pair stepped by t_f / 7.5 (t_f: the Eq. 5 integral) along its stress path: its bond meets
  // sigma_c in the eighth creep step, from 0.933 t_f to 1.067 t_f, corrodes to its floor within it (a
  // corrosion break, recorded at the step's start), and the halves fly apart in the equilibration after it.
  // At the step's middle the reported time is t_f; at its end, 8 / 7.5 t_f.
  for (const bool middle : {true, false}) {
    TensionPair pair = tension_pair();
    Engine &e = pair.engine;
    const PscParams &p = pair.p;
    const double tf = pair.tf;
    // Settled under its load on its true masses first: loaded at once on the hold's lighter ones, the bond
    // would overshoot past sigma_c in the first equilibration.
    ASSERT_TRUE(e.equilibrate(1e-9, 100000, 10));
    std::vector<double> crack_times, sample_times;
    e.on_crack = [&](const Crack &cr) { crack_times.push_back(cr.creep_time); };
    CreepControl c;
    c.scheme = creep_scheme("rapid");
    ASSERT_TRUE(c.scheme.failure_at_step_middle);
    c.scheme.failure_at_step_middle = middle;
    c.equilibrium_ratio = 1e-6;
    c.max_equilibrium_steps = 5000;
    c.duration = 10 * tf;
    c.until_failure = true;
    c.fixed_step = tf / 7.5;
    CreepHooks hooks;
    hooks.after_equilibrium = [&] { sample_times.push_back(e.creep_time); };
    std::string message;
    hooks.log = [&](const std::string &s) { message = s; };
    const CreepOutcome out = run_hold(e, p, c, hooks);
    ASSERT_EQ(out.status, RunStatus::Failed) << middle;
    EXPECT_EQ(out.creep_steps, 8) << middle;
    EXPECT_EQ(out.failing_step, c.fixed_step) << middle;
    const double expected = middle ? tf : 8 / 7.5 * tf;
    EXPECT_NEAR(out.time_to_failure, expected, 2e-3 * tf) << middle;
    ASSERT_EQ(crack_times.size(), 1u) << middle;
    ASSERT_EQ(sample_times.size(), 9u) << middle;
    EXPECT_NEAR(sample_times[7], 7 / 7.5 * tf, 1e-9 * tf)
        << "equilibrium held at the step's start; " << middle;
    EXPECT_EQ(crack_times[0], sample_times[7]) << middle;
    EXPECT_EQ(sample_times.back(), out.time_to_failure)
        << "the failure's sample at its creep time; " << middle;
    EXPECT_EQ(message.find("middle of the creep step") != std::string::npos, middle) << message;
  }
}

TEST(CreepRates, LinearAndParabolicStrainHistories) {
  // eps = k t (+ c (t - T/2)^2): the secondary rate (fit over [T/3, 2T/3]) is k in both cases by symmetry
  // (to the unevenness of the sampling);
  // the minimum of the windowed derivative is k, resp. about k - 0.8 c T (at t = 0.1 T).
  const double k = 3e-9, T = 1e6;
  for (double c : {0.0, 1e-15}) {
    std::vector<HistorySample> s;
    for (int i = 0; i <= 400; ++i) {
      const double t = T * std::pow(i / 400.0, 1.3);  // uneven spacing, like creep steps
      HistorySample h;
      h.stage = 2;
      h.creep_time = 5e5 + t;  // the hold starts at some creep time
      h.axial_strain = 0.004 + k * t + c * (t - T / 2) * (t - T / 2);
      h.lateral_strain = -0.5 * h.axial_strain;
      s.push_back(h);
    }
    HistorySample other;
    other.stage = 1;
    s.insert(s.begin(), other);  // samples of other stages are ignored
    const CreepRates r = creep_rates(s, 2);
    EXPECT_EQ(r.samples, 401);
    // Exact for a straight line; uneven sampling tilts the parabola's fit slightly.
    const double tol = c == 0.0 ? 1e-9 : 0.01;
    EXPECT_NEAR(r.secondary_axial, k, tol * k);
    EXPECT_NEAR(r.secondary_lateral, 0.5 * k, tol * k);
    const double expected_min = k - 2 * c * 0.4 * T;
    EXPECT_NEAR(r.min_axial, expected_min, 0.05 * k);
  }
}

TEST(CreepRates, CrackGrowthAgainstNormalisedTime) {
  // A hold from creep time 1e5 s failing at t_f = 1e6 s: one tensile crack per 1e4 s (100 before the
  // collapse), then 400 shear cracks in the collapse at t_f (same creep time). Crack counts of earlier
  // stages (30 tensile, 7 shear) are subtracted.
  const double t0 = 1e5, tf = 1e6;
  std::vector<HistorySample> s;
  HistorySample other;
  other.stage = 0;
  other.cracks_tensile = 30;
  s.push_back(other);
  for (int i = 0; i <= 100; ++i) {
    HistorySample h;
    h.stage = 1;
    h.creep_time = t0 + i * 1e4;
    h.cracks_tensile = 30 + i;
    h.cracks_shear = 7;
    s.push_back(h);
  }
  HistorySample collapse = s.back();
  collapse.cracks_shear += 400;
  s.push_back(collapse);
  // The last sample (index 101) sits at t_f - 0: it is part of the pre-collapse history only if < t_f.
  s[s.size() - 2].creep_time = t0 + tf - 1.0;
  std::int64_t before = -1;
  const auto g = crack_growth(s, 1, tf, 20, &before);
  ASSERT_EQ(g.size(), 21u);
  EXPECT_DOUBLE_EQ(g[0].fraction, 0.0);
  EXPECT_EQ(g[0].tensile, 0);
  EXPECT_EQ(g[10].tensile, 50);  // t = 0.5 t_f
  EXPECT_EQ(g[10].shear, 0);
  EXPECT_EQ(g[19].tensile, 95);
  EXPECT_DOUBLE_EQ(g[20].fraction, 1.0);
  EXPECT_EQ(g[20].tensile, 100);
  EXPECT_EQ(g[20].shear, 400);
  EXPECT_EQ(before, 100);
  EXPECT_TRUE(crack_growth(s, 1, 0.0).empty());  // no failure, no table
}

TEST(PscLaw, EachBondsOwnTensileStrengthIsInTheExponent) {
  PscParams p;
  BondState s = loaded_bond(2e-3, 0.5 * 40e6 * kPi * 4e-6);  // sigma = 20 MPa
  s.tensile_strength = 40e6;
  EXPECT_DOUBLE_EQ(psc_radius_rate(p, s), 0.5 * p.beta1 * std::exp(p.beta2 * 0.5));
  s.tensile_strength = 0;  // none of its own: the parameters' 55 MPa
  EXPECT_DOUBLE_EQ(psc_radius_rate(p, s), 0.5 * p.beta1 * std::exp(p.beta2 * 20e6 / 55e6));
  // At or above its own strength a bond does not corrode (it breaks in the strength check).
  s.tensile_strength = 20e6;
  EXPECT_EQ(psc_radius_rate(p, s), 0.0);
  EXPECT_FALSE(psc_active(p, s));
}

TEST(PscLaw, TimeToFailureUsesTheFrictionDependentShearStrength) {
  // A bond in bending (sigma from the moment) with a compressive normal force and a shear force: as R
  // shrinks, tau = |Fs|/(pi R^2) meets tau_c = c - (Fn/(pi R^2)) tan(phi) (Fn < 0) at
  // R*^2 = (|Fs| + Fn tan(phi))/(pi c), before the bending stress reaches sigma_c.
  PscParams p;
  p.friction_tan = std::tan(40.0 * kPi / 180.0);
  const double r = 2e-3, a = kPi * r * r;
  const double fn = -10e6 * a, fs = 0.95 * (p.shear_strength - (fn / a) * p.friction_tan) * a;
  // Bending moment giving sigma = Fn/A + |M| R/I = 20 MPa (active, well below sigma_c).
  const double inertia = 0.25 * kPi * r * r * r * r, mb = (20e6 - fn / a) * inertia / r;
  const BondState s = loaded_bond(r, fn, {fs, 0, 0}, 0, {0, mb, 0});
  const double rstar = std::sqrt((fs + fn * p.friction_tan) / (kPi * p.shear_strength));
  ASSERT_LT(rstar, r);
  // The bending stress at R*: sigma = Fn/(pi R*^2) + 4|M|/(pi R*^3), below sigma_c, so shear comes first.
  ASSERT_LT(fn / (kPi * rstar * rstar) + 4 * mb / (kPi * rstar * rstar * rstar), p.tensile_strength);
  const double expected = (r - rstar) / psc_radius_rate(p, 20e6);
  EXPECT_NEAR(psc_time_to_failure(p, s), expected, 1e-9 * expected);
  p.friction_tan = 0;  // without friction tau_c = c is met sooner
  EXPECT_LT(psc_time_to_failure(p, s), 0.5 * expected);
}
