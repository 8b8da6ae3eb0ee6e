#pragma once
// Chooses how many threads the DEM's parallel loops use from the step times the machine actually gives.
//
// On a machine where other work holds some cores (a shared laptop, a cluster node, tests run side by
// side), a thread that the kernel parks stalls every barrier of the step, and two threads can run many
// times slower than one. The governor keeps a team size, times the steps it runs, and now and then runs a
// short probe window on half or twice the team; it moves to the probed team when its median step is
// clearly shorter. Results do not depend on the team (every reduction runs in a fixed order), so a switch
// changes only the speed.
//
// Schedule: a probe every `period` steps, of kWindow steps on the other team (its first step is left out,
// it pays for waking the threads) against the kWindow steps just before it on the current one. The period
// starts at kMinPeriod, doubles after each probe that confirms the current team (up to kMaxPeriod) and
// falls back to kMinPeriod after a switch. With a probe per kMaxPeriod steps, a probe on the slower team
// costs a fraction of a percent of the run.
#include <algorithm>
#include <array>
#include <cstdint>

namespace rockcreep::dem {

class ThreadGovernor {
 public:
  static constexpr int kWindow = 16;
  static constexpr std::int64_t kMinPeriod = 256;
  static constexpr std::int64_t kMaxPeriod = 16384;
  static constexpr double kGain = 0.9;  // switch when the probe's median step is below 0.9 x the current's

  // The team of the next step, given the most threads allowed now (>= 1).
  int team(int max_team) {
    max_ = std::max(1, max_team);
    if (team_ < 1 || team_ > max_) team_ = max_;
    if (probing_) return std::min(probe_team_, max_);
    return team_;
  }

  // The wall time (s) of the step just run on the team that team() returned.
  void record(double seconds) {
    if (max_ <= 1) return;
    if (probing_) {
      if (probe_n_ >= 0) probe_[probe_n_] = seconds;  // probe_n_ = -1: the wake-up step, left out
      if (++probe_n_ < kWindow) return;
      probing_ = false;
      const double current = median(base_), other = median(probe_);
      if (other < kGain * current) {
        team_ = probe_team_;
        period_ = kMinPeriod;
      } else {
        period_ = std::min(2 * period_, kMaxPeriod);
      }
      since_ = 0;
      ++probes_;
      return;
    }
    ++since_;
    const std::int64_t into_window = since_ - (period_ - kWindow);
    if (into_window >= 0) base_[into_window] = seconds;
    if (since_ < period_) return;
    // Alternate the direction of the probe where both exist.
    const int down = std::max(1, team_ / 2), up = std::min(max_, 2 * team_);
    const bool go_down = team_ > 1 && (up == team_ || !last_down_);
    probe_team_ = go_down ? down : up;
    last_down_ = go_down;
    probing_ = true;
    probe_n_ = -1;
  }

  int current() const { return team_; }  // the team outside probes
  std::int64_t probes() const { return probes_; }

 private:
  static double median(std::array<double, kWindow> v) {
    std::nth_element(v.begin(), v.begin() + kWindow / 2, v.end());
    return v[kWindow / 2];
  }

  int max_ = 1, team_ = 0, probe_team_ = 1;
  bool probing_ = false, last_down_ = false;
  int probe_n_ = 0;
  std::int64_t since_ = 0, period_ = kMinPeriod, probes_ = 0;
  std::array<double, kWindow> base_{}, probe_{};
};

}  // namespace rockcreep::dem
