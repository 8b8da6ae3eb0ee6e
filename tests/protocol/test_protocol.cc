// The protocol layer: what a stage means (plan_stage), what it inherits (resolve_protocol), how it ends
// (StageMonitor) and the runner that drives an engine through the stages.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "protocol/monitor.h"
#include "protocol/plan.h"
#include "protocol/runner.h"

namespace rockcreep::protocol {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Stage make(StageKind kind, double target = 0) {
  Stage s;
  s.kind = kind;
  s.target_axial_stress = target;
  return s;
}

TEST(protocol_Plan, HoldKeepsTheCurrentStressUnlessGivenOne) {
  Stage hold = make(StageKind::Hold);
  hold.duration = 3600;
  const SpecimenState now{30e6, 5e6, 0.004};
  StagePlan p = plan_stage(hold, now);
  EXPECT_DOUBLE_EQ(p.sigma1_start, 30e6);
  EXPECT_DOUBLE_EQ(p.sigma1(1800), 30e6);
  EXPECT_DOUBLE_EQ(p.sigma3(1800), 5e6) << "confinement persists";
  EXPECT_DOUBLE_EQ(p.duration, 3600);
  EXPECT_FALSE(p.ramp);
  EXPECT_FALSE(p.until_failure);

  hold.target_axial_stress = 35e6, hold.until_failure = true, hold.duration = kInf;
  p = plan_stage(hold, now);
  EXPECT_DOUBLE_EQ(p.sigma1_start, 35e6);
  EXPECT_DOUBLE_EQ(p.sigma1_end, 35e6);
  EXPECT_TRUE(p.until_failure);
  EXPECT_TRUE(std::isinf(p.duration));
}

TEST(protocol_Plan, ConfinementIsHydrostaticAndPersists) {
  Stage confine = make(StageKind::Confine);
  confine.confining_pressure = 10e6;
  confine.stress_rate = 0.5e6;
  const StagePlan c = plan_stage(confine, SpecimenState{});
  EXPECT_TRUE(c.ramp);
  EXPECT_DOUBLE_EQ(c.duration, 20);
  EXPECT_DOUBLE_EQ(c.sigma1(10), 5e6);
  EXPECT_DOUBLE_EQ(c.sigma3(10), 5e6);
  EXPECT_DOUBLE_EQ(c.sigma1_rate(), 0.5e6);
  EXPECT_DOUBLE_EQ(c.end_state().sigma3, 10e6);

  // A later stage runs at the pressure the specimen has, whatever its own field says.
  Stage load = make(StageKind::LoadStress, 40e6);
  load.stress_rate = 1e6;
  load.confining_pressure = 0;
  const StagePlan l = plan_stage(load, c.end_state());
  EXPECT_DOUBLE_EQ(l.sigma3(0), 10e6);
  EXPECT_DOUBLE_EQ(l.sigma3(15), 10e6);
  EXPECT_DOUBLE_EQ(l.duration, 30) << "from 10 to 40 MPa at 1 MPa/s";
  EXPECT_DOUBLE_EQ(l.sigma1(15), 25e6);
  EXPECT_DOUBLE_EQ(l.sigma1(1e9), 40e6) << "the ramp stops at its target";

  Stage unload = make(StageKind::Unload, 20e6);
  const StagePlan u = plan_stage(unload, l.end_state());
  EXPECT_DOUBLE_EQ(u.duration, 20);
  EXPECT_DOUBLE_EQ(u.sigma1_rate(), -1e6);
}

TEST(protocol_Plan, StrainRampEndsAtAnAbsoluteStrain) {
  Stage ramp = make(StageKind::LoadStrain);
  ramp.axial_strain_rate = 1e-5;
  ramp.max_axial_strain = 0.02;
  ramp.post_peak_fraction = 0.8;
  const StagePlan p = plan_stage(ramp, SpecimenState{5e6, 5e6, 0.001});
  EXPECT_TRUE(p.strain_control);
  EXPECT_FALSE(p.ramp);
  EXPECT_DOUBLE_EQ(p.axial_strain_limit, 0.02);
  EXPECT_NEAR(p.duration, 0.019 / 1e-5, 1e-9);
  EXPECT_DOUBLE_EQ(p.post_peak_fraction, 0.8);
  EXPECT_DOUBLE_EQ(p.sigma3(100), 5e6);
}

TEST(protocol_Resolve, StagesInheritPressureAndHeldStress) {
  Stage confine = make(StageKind::Confine);
  confine.confining_pressure = 5e6;
  Stage hold = make(StageKind::Hold);
  hold.duration = 10;
  Stage hold2 = make(StageKind::Hold, 50e6);
  hold2.duration = 10;
  std::vector<Stage> p = {confine, make(StageKind::LoadStress, 40e6), hold,
                          hold2,   make(StageKind::Unload, 20e6),     hold};
  resolve_protocol(p);
  for (const Stage &s : p) EXPECT_DOUBLE_EQ(s.confining_pressure, 5e6);
  EXPECT_DOUBLE_EQ(p[0].target_axial_stress, 5e6) << "a confinement first is hydrostatic";
  EXPECT_DOUBLE_EQ(p[2].target_axial_stress, 40e6) << "a hold keeps what the ramp reached";
  EXPECT_DOUBLE_EQ(p[3].target_axial_stress, 50e6) << "a given target stays";
  EXPECT_DOUBLE_EQ(p[5].target_axial_stress, 20e6) << "after the unload";
}

TEST(protocol_Resolve, RefusesWhatCannotBeRun) {
  Stage ramp = make(StageKind::LoadStrain);
  ramp.axial_strain_rate = 1e-5;
  Stage hold = make(StageKind::Hold);
  hold.duration = 10;
  std::vector<Stage> p = {ramp, hold};
  try {
    resolve_protocol(p);
    FAIL() << "a hold after a strain-controlled ramp needs its stress";
  } catch (const ProtocolError &e) {
    EXPECT_EQ(e.stage(), 1u);
    EXPECT_EQ(e.key(), "axial_stress");
  }
  p = {ramp, make(StageKind::Hold, 30e6)};
  p[1].duration = 10;
  EXPECT_NO_THROW(resolve_protocol(p)) << "with its own target it can";

  p = {make(StageKind::LoadStress, 20e6), make(StageKind::Unload, 30e6)};
  try {
    resolve_protocol(p);
    FAIL() << "an unload cannot go up";
  } catch (const ProtocolError &e) {
    EXPECT_EQ(e.stage(), 1u);
    EXPECT_EQ(e.key(), "axial_stress");
    EXPECT_NE(std::string(e.what()).find("20 MPa"), std::string::npos) << e.what();
  }
}

TEST(protocol_Check, NamesTheKeyAndTheRange) {
  auto key_of = [](const Stage &s) {
    try {
      check_stage(s, 3);
    } catch (const ProtocolError &e) {
      EXPECT_EQ(e.stage(), 3u);
      EXPECT_NE(std::string(e.what()).find("protocol[3]." + e.key() + " = "), std::string::npos) << e.what();
      return e.key();
    }
    return std::string();
  };
  Stage ramp = make(StageKind::LoadStrain);
  EXPECT_EQ(key_of(ramp), "axial_strain_rate") << "no default strain rate";
  ramp.axial_strain_rate = 1e-5;
  EXPECT_EQ(key_of(ramp), "");
  ramp.max_axial_strain = 0.6;
  EXPECT_EQ(key_of(ramp), "max_axial_strain");
  Stage hold = make(StageKind::Hold);
  EXPECT_EQ(key_of(hold), "duration") << "an endless hold must be until failure";
  hold.until_failure = true;
  EXPECT_EQ(key_of(hold), "");
  hold.target_axial_stress = std::nan("");
  EXPECT_EQ(key_of(hold), "axial_stress");
  Stage load = make(StageKind::LoadStress, 10e6);
  load.stress_rate = 0;
  EXPECT_EQ(key_of(load), "rate");
  Stage confine = make(StageKind::Confine);
  confine.confining_pressure = -1;
  EXPECT_EQ(key_of(confine), "pressure");
}

StepOutcome at(double t, double stress, double strain, double dt = 1) {
  StepOutcome o;
  o.time = t, o.dt = dt, o.axial_stress = stress, o.axial_strain = strain;
  return o;
}

TEST(protocol_Monitor, StrainRampEndsAfterThePeakOrAtItsStrainLimit) {
  Stage ramp = make(StageKind::LoadStrain);
  ramp.axial_strain_rate = 1e-3, ramp.post_peak_fraction = 0.7, ramp.max_axial_strain = 0.02;
  const StagePlan plan = plan_stage(ramp, SpecimenState{5e6, 5e6, 0});
  StageMonitor m(plan, 0, 0);
  // The first samples sit at the confinement with noise: no peak yet.
  EXPECT_EQ(m.after_step(at(0.1, 5.0001e6, 1e-4)), StageEnd::Continue);
  EXPECT_EQ(m.after_step(at(0.2, 5.0e6, 2e-4)), StageEnd::Continue);
  // Load to a peak of 60 MPa at 0.5%, then soften.
  int ended_at = -1;
  for (int i = 1; i <= 200 && ended_at < 0; ++i) {
    const double e = 2e-4 + i * 5e-5;
    const double s = e <= 0.005 ? 5e6 + 55e6 * e / 0.005 : 60e6 - 40e6 * (e - 0.005) / 0.005;
    if (m.after_step(at(e / 1e-3, s, e)) != StageEnd::Continue) ended_at = i;
  }
  ASSERT_GT(ended_at, 0);
  EXPECT_DOUBLE_EQ(m.peak_axial_stress(), 60e6);
  EXPECT_NEAR(m.axial_strain_at_peak(), 0.005, 1e-12);
  EXPECT_TRUE(m.past_peak());
  const double e_end = 2e-4 + ended_at * 5e-5;
  EXPECT_NEAR(e_end, 0.005 + 0.3 * 60e6 / 40e6 * 0.005, 6e-5) << "first sample below 0.7 x peak";

  // Without softening the strain limit ends it.
  StageMonitor hard(plan, 0, 0);
  StageEnd end = StageEnd::Continue;
  double e = 0;
  while (end == StageEnd::Continue && e < 0.1)
    e += 1e-3, end = hard.after_step(at(e / 1e-3, 5e6 + 1e10 * e, e));
  EXPECT_EQ(end, StageEnd::NextStage);
  EXPECT_NEAR(e, 0.02, 1e-9);
  EXPECT_FALSE(hard.past_peak());
}

TEST(protocol_Monitor, HoldEndsAtItsDurationAtFailureOrWhenStable) {
  Stage hold = make(StageKind::Hold, 30e6);
  hold.duration = 100;
  const StagePlan p = plan_stage(hold, SpecimenState{30e6, 0, 0.003});
  StageMonitor m(p, 1000, 0.003);
  EXPECT_DOUBLE_EQ(m.end_time(), 1100);
  EXPECT_DOUBLE_EQ(m.step_within(1000, 30), 30);
  EXPECT_DOUBLE_EQ(m.step_within(1090, 30), 10) << "lands on the stage's end";
  EXPECT_EQ(m.after_step(at(1050, 30e6, 0.0031)), StageEnd::Continue);
  EXPECT_EQ(m.after_step(at(1100, 30e6, 0.0032)), StageEnd::NextStage);
  EXPECT_EQ(m.status(), RunStatus::Completed);

  hold.until_failure = true, hold.duration = kInf;
  const StagePlan q = plan_stage(hold, SpecimenState{30e6, 0, 0.003});
  StageMonitor f(q, 1000, 0.003, 1e-14);
  EXPECT_DOUBLE_EQ(f.step_within(1e12, 5), 5) << "no end but failure";
  EXPECT_EQ(f.after_step(at(2000, 30e6, 0.0031, 1000)), StageEnd::Continue);
  StepOutcome boom = at(2500, 30e6, 0.01, 500);
  boom.failed = true;
  EXPECT_EQ(f.after_step(boom), StageEnd::Failed);
  EXPECT_EQ(f.status(), RunStatus::Failed);
  EXPECT_DOUBLE_EQ(f.time_to_failure(), 1500);
  EXPECT_TRUE(ends_run(StageEnd::Failed));

  StageMonitor s(q, 1000, 0.003, 1e-14);
  StepOutcome quiet = at(1e6, 30e6, 0.003 + 1e-12, 1e3);  // 1e-15 1/s
  quiet.damage_growing = false, quiet.inelastic_rate = 1e-16;
  EXPECT_EQ(s.after_step(quiet), StageEnd::Stable);
  EXPECT_EQ(s.status(), RunStatus::Stable);
  EXPECT_FALSE(ends_run(StageEnd::Stable)) << "a stable hold ends only itself";
  StageMonitor g(q, 1000, 0.003, 1e-14);
  quiet.damage_growing = true;
  EXPECT_EQ(g.after_step(quiet), StageEnd::Continue) << "damage still grows";

  StageMonitor stop(q, 1000, 0.003);
  StepOutcome asked = at(1200, 30e6, 0.0031);
  asked.stop_requested = true;
  EXPECT_EQ(stop.after_step(asked), StageEnd::Stopped);
  EXPECT_TRUE(ends_run(StageEnd::Stopped));
}

TEST(protocol_Monitor, AHoldShorterThanTheClocksResolutionIsOverAtOnce) {
  // A hold of 1e-3 s after 1e3 s: one step of 1e-3 s, then over (an engine must not loop on dt = 0).
  Stage hold = make(StageKind::Hold);
  hold.duration = 1e-3;
  StageMonitor m(plan_stage(hold, SpecimenState{20e6, 0, 0}), 1000, 0);
  const double h = m.step_within(1000, 1);
  EXPECT_NEAR(h, 1e-3, 1e-12);
  EXPECT_EQ(m.step_within(1000 + h, 1), 0);
  EXPECT_EQ(m.after_step(at(1000 + h, 20e6, 0, h)), StageEnd::NextStage);
  for (double d : {1e-11, 1e-300}) {
    hold.duration = d;
    StageMonitor tiny(plan_stage(hold, SpecimenState{20e6, 0, 0}), 1000, 0);
    EXPECT_EQ(tiny.step_within(1000, 1), 0) << d;
  }
}

// An engine whose specimen follows the plan exactly, and fails in the hold it is told to.
class FakeSpecimen : public Specimen {
 public:
  explicit FakeSpecimen(std::size_t fail_in) : fail_in_(fail_in) {}
  SpecimenState state() const override { return state_; }
  StageEnd run_stage(std::size_t index, const Stage &, const StagePlan &plan) override {
    plans.push_back(plan);
    ran.push_back(index);
    if (index == fail_in_) return StageEnd::Failed;
    state_ = plan.end_state();
    if (!plan.strain_control) state_.axial_strain = plan.sigma1_end / 10e9;
    return StageEnd::NextStage;
  }
  std::vector<StagePlan> plans;
  std::vector<std::size_t> ran;

 private:
  std::size_t fail_in_;
  SpecimenState state_;
};

TEST(protocol_Runner, PlansEachStageFromTheStateTheOneBeforeLeft) {
  Stage confine = make(StageKind::Confine);
  confine.confining_pressure = 5e6;
  Stage hold = make(StageKind::Hold);
  hold.duration = 10;
  const std::vector<Stage> p = {confine, make(StageKind::LoadStress, 40e6), hold,
                                make(StageKind::Unload, 10e6), hold};
  FakeSpecimen all(99);
  ProtocolOutcome out = run_protocol(p, all);
  EXPECT_EQ(out.next_stage, 5u);
  EXPECT_EQ(out.last, StageEnd::NextStage);
  ASSERT_EQ(all.plans.size(), 5u);
  EXPECT_DOUBLE_EQ(all.plans[1].sigma1_start, 5e6) << "the load starts where the confinement left it";
  EXPECT_DOUBLE_EQ(all.plans[1].sigma3_start, 5e6);
  EXPECT_DOUBLE_EQ(all.plans[1].duration, 35);
  EXPECT_DOUBLE_EQ(all.plans[2].sigma1_start, 40e6) << "the hold keeps it";
  EXPECT_DOUBLE_EQ(all.plans[4].sigma1_start, 10e6) << "the second hold keeps the unloaded stress";
  EXPECT_DOUBLE_EQ(all.plans[4].sigma3_start, 5e6);

  FakeSpecimen fails(2);
  out = run_protocol(p, fails);
  EXPECT_EQ(out.last, StageEnd::Failed);
  EXPECT_EQ(out.next_stage, 2u);
  EXPECT_EQ(fails.ran, (std::vector<std::size_t>{0, 1, 2})) << "nothing runs after a failure";

  FakeSpecimen resumed(99);
  out = run_protocol(p, resumed, 3);
  EXPECT_EQ(resumed.ran, (std::vector<std::size_t>{3, 4}));
}

}  // namespace
}  // namespace rockcreep::protocol
