// How a stage of the protocol ends, decided after every accepted step. Shared by the 3D cylinder
// (fem/cylinder_run.cc) and the 0-D driver (fem/material_point.cc), so that both end stages, detect
// failure, stability, a stop request and the time limit by the same rules and report the same creep rates.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "fem/config.h"
#include "fem/history_stats.h"
#include "fem/protocol.h"
#include "fem/records.h"

namespace rockcreep::fem {

// What the engine measured over one accepted step.
struct StepOutcome {
  double time = 0;              // s, end of the step
  double dt = 0;                // s, length of the step
  double axial_stress = 0;      // Pa, compression positive
  double axial_strain = 0;      // -, shortening positive
  double lateral_strain = 0;    // -, dilation negative
  bool failed = false;          // some point reached critical damage or runaway creep
  double inelastic_rate = 0;    // 1/s, largest equivalent inelastic (viscoplastic) strain rate
  bool damage_growing = false;  // some point's damage grew over the step
  bool stop_requested = false;  // the observer asked to stop (reduced over all ranks by the caller)
  bool at_time_limit = false;   // the step ended on solver.max_time
};

enum class StageEnd { Continue, NextStage, Failed, Stable, Stopped, TimeLimit };

// True for the outcomes that end the whole run, not only the stage.
inline bool ends_run(StageEnd e) {
  return e == StageEnd::Failed || e == StageEnd::Stopped || e == StageEnd::TimeLimit;
}

class StageMonitor {
 public:
  // t0: time at the start of the stage; axial, lateral: strains then.
  StageMonitor(const Stage &stage, const StagePlan &plan, const Solver &solver, double t0, double axial,
               double lateral)
      : stage_(stage), plan_(plan), solver_(solver), t0_(t0), t_{t0}, axial_{axial}, lateral_{lateral} {}

  // Records the step and says what follows it; sets result.status (and t_f, the peak) accordingly.
  // Order: failure, the post-peak end of a strain-controlled stage, stability of a hold until failure,
  // a stop request, the time limit.
  StageEnd after_step(const StepOutcome &s, Result &result) {
    t_.push_back(s.time), axial_.push_back(s.axial_strain), lateral_.push_back(s.lateral_strain);
    if (s.failed) return fail(s.time, result);
    if (plan_.strain_control) {
      peak_ = std::max(peak_, s.axial_stress);
      result.peak_axial_stress = std::max(result.peak_axial_stress, s.axial_stress);
      if (peak_ > 0 && s.axial_stress < stage_.post_peak_fraction * peak_) return StageEnd::NextStage;
    }
    // A hold until failure whose creep has died out (below the threshold) is stable: it would never fail.
    if (stage_.kind == StageKind::Hold && stage_.until_failure && s.dt > 0 && !s.damage_growing) {
      const std::size_t n = axial_.size();
      const double rate = std::abs(axial_[n - 1] - axial_[n - 2]) / s.dt;
      if (rate < solver_.stable_strain_rate && s.inelastic_rate < solver_.stable_strain_rate) {
        result.status = RunStatus::Stable;
        return StageEnd::Stable;
      }
    }
    if (s.stop_requested) {
      result.status = RunStatus::Stopped;
      return StageEnd::Stopped;
    }
    if (s.at_time_limit) {
      result.status = RunStatus::TimeLimit;
      return StageEnd::TimeLimit;
    }
    return StageEnd::Continue;
  }

  // The engine found no equilibrium (3D) or the integrator gave up (0-D) at time t: the specimen failed.
  StageEnd fail(double t, Result &result) const {
    result.status = RunStatus::Failed;
    if (stage_.kind == StageKind::Hold) result.time_to_failure = t - t0_;
    return StageEnd::Failed;
  }

  // At the end of a hold stage: its creep rates (history_stats.h) into result.
  void finish(Result &result) const {
    if (stage_.kind != StageKind::Hold) return;
    const CreepRates r = creep_rates(t_, axial_, lateral_);
    result.min_axial_strain_rate = r.min_axial;
    result.secondary_axial_strain_rate = r.secondary_axial;
    result.min_lateral_strain_rate = r.min_lateral;
    result.secondary_lateral_strain_rate = r.secondary_lateral;
  }

 private:
  const Stage &stage_;
  const StagePlan plan_;
  const Solver &solver_;
  const double t0_;
  double peak_ = 0;
  std::vector<double> t_, axial_, lateral_;
};

}  // namespace rockcreep::fem
