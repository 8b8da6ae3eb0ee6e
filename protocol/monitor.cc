#include "protocol/monitor.h"

#include <algorithm>

namespace rockcreep::protocol {

namespace {
// A strain-controlled stage has found its peak once the stress is this far above the confinement (Pa):
// below it the "peak" is the noise of the first samples.
constexpr double kPeakMargin = 1e3;
}  // namespace

StageMonitor::StageMonitor(const StagePlan &plan, double t0, double axial, double stable_strain_rate)
    : plan_(plan),
      t0_(t0),
      t_end_(t0 + plan.duration),
      stable_rate_(stable_strain_rate),
      last_axial_(axial) {}

StageEnd StageMonitor::after_step(const StepOutcome &s) {
  const double previous_axial = last_axial_;
  last_axial_ = s.axial_strain;
  if (s.failed) return fail(s.time);
  if (plan_.strain_control) {
    if (s.axial_stress > peak_) peak_ = s.axial_stress, strain_at_peak_ = s.axial_strain;
    past_peak_ = peak_ > plan_.sigma3_start + kPeakMargin && s.axial_strain > strain_at_peak_ &&
                 s.axial_stress < plan_.post_peak_fraction * peak_;
    if (past_peak_ || s.axial_strain >= plan_.axial_strain_limit) return StageEnd::NextStage;
  }
  if (plan_.kind == StageKind::Hold && plan_.until_failure && stable_rate_ > 0 && s.dt > 0 &&
      !s.damage_growing) {
    const double rate = std::abs(s.axial_strain - previous_axial) / s.dt;
    if (rate < stable_rate_ && s.inelastic_rate < stable_rate_) {
      status_ = RunStatus::Stable;
      return StageEnd::Stable;
    }
  }
  if (s.stop_requested) {
    status_ = RunStatus::Stopped;
    return StageEnd::Stopped;
  }
  if (s.at_time_limit) {
    status_ = RunStatus::TimeLimit;
    return StageEnd::TimeLimit;
  }
  if (step_within(s.time, 1) == 0) return StageEnd::NextStage;
  return StageEnd::Continue;
}

StageEnd StageMonitor::fail(double t) {
  status_ = RunStatus::Failed;
  if (plan_.kind == StageKind::Hold) t_f_ = t - t0_;
  return StageEnd::Failed;
}

double StageMonitor::step_within(double t, double h) const {
  if (!(t < t_end_)) return 0;
  if (std::isinf(t_end_)) return h;
  const double left = t_end_ - t;
  // What is left is lost in the clock's rounding at t: the stage has run its course.
  if (left <= 1e-12 * std::max(std::abs(t), plan_.duration)) return 0;
  return std::min(h, left);
}

}  // namespace rockcreep::protocol
