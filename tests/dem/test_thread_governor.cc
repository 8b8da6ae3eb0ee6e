// The thread governor (dem/thread_governor.h) fed with step times of a model machine: it must settle on
// the faster team, stay there with ever rarer probes, and come back when the machine changes.
#include <gtest/gtest.h>

#include <functional>

#include "dem/thread_governor.h"

using rockcreep::dem::ThreadGovernor;

namespace {

// Runs `steps` steps on a machine whose step time on a team is seconds(team); returns the steps run on
// each team (index = team).
std::array<std::int64_t, 9> run(ThreadGovernor &g, int max_team, std::int64_t steps,
                                const std::function<double(int)> &seconds) {
  std::array<std::int64_t, 9> on{};
  for (std::int64_t s = 0; s < steps; ++s) {
    const int team = g.team(max_team);
    EXPECT_GE(team, 1);
    EXPECT_LE(team, max_team);
    ++on[team];
    g.record(seconds(team));
  }
  return on;
}

}  // namespace

TEST(ThreadGovernor, IdleMachineKeepsAllThreadsAndProbesRarely) {
  ThreadGovernor g;
  // Two threads at 1.8x the speed of one.
  const auto on = run(g, 2, 200000, [](int team) { return team == 2 ? 1.0e-3 : 1.8e-3; });
  EXPECT_EQ(g.current(), 2);
  // Probes double their period up to kMaxPeriod: a handful of 16-step windows on one thread.
  EXPECT_LT(on[1], 30 * (ThreadGovernor::kWindow + 1));
  EXPECT_LT(static_cast<double>(on[1]) / 200000, 0.01);
}

TEST(ThreadGovernor, BusyCoreKeepsOneThreadAndCutsTheProbesShort) {
  ThreadGovernor g;
  // A partner thread parked by the kernel: two threads 5x slower than one.
  const auto on = run(g, 2, 100000, [](int team) { return team == 2 ? 5.0e-3 : 1.0e-3; });
  EXPECT_EQ(g.current(), 1);
  // Only the probes ran on two threads, each ended once it could not win: about 0.9 x 31 ms of one
  // thread's window is spent in 7 steps of 5 ms (the wake-up step besides).
  ASSERT_GT(g.probes(), 5);
  EXPECT_LE(on[2], g.probes() * 8);
}

TEST(ThreadGovernor, StallsAtBarriersCountEvenWhenMostStepsAreFast) {
  ThreadGovernor g;
  // What a busy machine does to two threads: most steps at 0.4 ms, every fourth one stalled for a time
  // slice of the parked partner (40 ms); one thread runs every step at 0.75 ms.
  std::int64_t s = 0;
  run(g, 2, 50000, [&](int team) { return team == 2 ? (++s % 4 == 0 ? 40e-3 : 0.4e-3) : 0.75e-3; });
  EXPECT_EQ(g.current(), 1);
}

TEST(ThreadGovernor, ComesBackWhenTheCoreIsFreedAgain) {
  ThreadGovernor g;
  bool busy = true;
  auto machine = [&](int team) { return team == 2 ? (busy ? 5.0e-3 : 1.0e-3) : 1.8e-3; };
  run(g, 2, 50000, machine);
  ASSERT_EQ(g.current(), 1);
  busy = false;
  // The probe period is at most kMaxPeriod: within two periods the governor is back on two threads.
  run(g, 2, 2 * ThreadGovernor::kMaxPeriod + 2 * ThreadGovernor::kWindow, machine);
  EXPECT_EQ(g.current(), 2);
}

TEST(ThreadGovernor, NoiseBelowTheMarginDoesNotSwitch) {
  ThreadGovernor g;
  // Two threads 5% faster than one, and a long step (a neighbour rebuild) every 50 steps on either team:
  // a window holds at most one of them, which is left out, and the 5% gap is below the 10% margin, so the
  // run stays where it started.
  std::int64_t s = 0;
  run(g, 2, 100000, [&](int team) { return (++s % 50 == 0 ? 20e-3 : 1.0e-3) * (team == 2 ? 0.95 : 1.0); });
  EXPECT_EQ(g.current(), 1);
}

TEST(ThreadGovernor, ManyCoresHalveAndDoubleTheTeam) {
  ThreadGovernor g;
  // Eight threads allowed, four cores free: the step time is best on four.
  auto machine = [](int team) { return team <= 4 ? 8.0e-3 / team : 20e-3; };
  run(g, 8, 100000, machine);
  EXPECT_EQ(g.current(), 4);
  // The cap can fall under the team (a smaller specimen): the team follows it at once.
  EXPECT_LE(g.team(2), 2);
}

TEST(ThreadGovernor, OneThreadAllowedNeverProbes) {
  ThreadGovernor g;
  const auto on = run(g, 1, 10000, [](int) { return 1e-3; });
  EXPECT_EQ(on[1], 10000);
  EXPECT_EQ(g.probes(), 0);
}
