#pragma once
// Chooses how many threads the DEM's parallel loops use from the step times the machine actually gives.
//
// On a machine where other work holds some cores (a shared laptop, a cluster node, tests run side by
// side), a thread that the kernel parks stalls every barrier of the step, and two threads can run many
// times slower than one. The governor keeps a team size, times the steps it runs, and now and then runs a
// short probe on half or twice the team; it moves to the probed team when the probe's typical step (the
// window's mean without its longest step, so that a step that rebuilt the neighbour lists does not count
// while stalls at barriers do) is clearly shorter. Results do not depend on the team (every reduction runs
// in a fixed order), so a switch changes only the speed.
//
// Schedule: the run starts on one thread. A probe comes every `period` steps: up to kWindow steps on the
// other team (its first step is left out, it pays for waking the threads) against the current team's
// typical step over the period before it, ended as soon as it cannot win, so a probe on a much slower team
// costs about one window of the current team's time. The period starts at kMinPeriod, doubles after each
// probe that confirms the current team (up to kMaxPeriod; the next probe then goes the other way) and falls
// back to kMinPeriod after a switch (the next probe goes the same way: from one thread up to all of them in a
// few probes).
#include <algorithm>
#include <array>
#include <cstdint>

namespace rockcreep::dem {

class ThreadGovernor {
 public:
  static constexpr int kWindow = 32;
  static constexpr std::int64_t kMinPeriod = 64;
  static constexpr std::int64_t kMaxPeriod = 16384;
  static constexpr double kGain = 0.9;  // switch when the probe's typical step is below 0.9 x the current's

  // The team of the next step, given the most threads allowed now (>= 1).
  int team(int max_team) {
    max_ = std::max(1, max_team);
    if (team_ < 1) team_ = 1;
    if (team_ > max_) team_ = max_;
    if (probing_) return std::min(probe_team_, max_);
    return team_;
  }

  // The wall time (s) of the step just run on the team that team() returned.
  void record(double seconds) {
    if (max_ <= 1) return;
    if (probing_) {
      if (probe_n_ >= 0) {  // probe_n_ = -1: the wake-up step, left out
        probe_sum_ += seconds;
        probe_longest_ = std::max(probe_longest_, seconds);
      }
      ++probe_n_;
      // The probe's typical step can only grow from here: once it cannot win, it ends.
      const double bar = kGain * base_typical_ * (kWindow - 1);
      const bool lost = probe_sum_ - probe_longest_ >= bar;
      if (probe_n_ < kWindow && !lost) return;
      probing_ = false;
      ++probes_;
      since_ = 0;
      if (!lost) {
        team_ = probe_team_;
        period_ = kMinPeriod;  // the machine changed: look again soon, the same way
      } else {
        period_ = std::min(2 * period_, kMaxPeriod);
        next_down_ = !next_down_;
      }
      return;
    }
    ++since_;
    // The current team's typical step over the whole period, measured as the probe's: each block of
    // kWindow steps without its longest step (bursts of stalls anywhere in the period count).
    block_sum_ += seconds;
    block_longest_ = std::max(block_longest_, seconds);
    if (++block_n_ == kWindow) {
      period_sum_ += block_sum_ - block_longest_;
      period_n_ += kWindow - 1;
      block_sum_ = block_longest_ = 0.0;
      block_n_ = 0;
    }
    if (since_ < period_) return;
    const bool can_down = team_ > 1, can_up = team_ < max_;
    if (!can_down && !can_up) {
      since_ = 0;
      return;
    }
    const bool down = next_down_ ? can_down : !can_up;
    probe_team_ = down ? std::max(1, team_ / 2) : std::min(max_, 2 * team_);
    next_down_ = down;
    base_typical_ = period_n_ > 0 ? period_sum_ / period_n_ : 0.0;
    period_sum_ = block_sum_ = block_longest_ = 0.0;
    period_n_ = block_n_ = 0;
    probing_ = true;
    probe_n_ = -1;
    probe_sum_ = probe_longest_ = 0.0;
  }

  int current() const { return team_; }  // the team outside probes
  std::int64_t probes() const { return probes_; }

 private:
  int max_ = 1, team_ = 0, probe_team_ = 1;
  bool probing_ = false, next_down_ = false;
  int probe_n_ = 0;
  double probe_sum_ = 0.0, probe_longest_ = 0.0, base_typical_ = 0.0;
  std::int64_t since_ = 0, period_ = kMinPeriod, probes_ = 0;
  double period_sum_ = 0.0, block_sum_ = 0.0, block_longest_ = 0.0;
  std::int64_t period_n_ = 0;
  int block_n_ = 0;
};

}  // namespace rockcreep::dem
