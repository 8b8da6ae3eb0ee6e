// The FEM's side of the stage rules (protocol/monitor.h): the same monitor for the 3D cylinder
// (fem/cylinder_run.cc) and the 0-D driver (fem/material_point.cc), writing what it decides into the
// FEM's Result and, at the end of a hold, its creep rates.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "fem/config.h"
#include "fem/history_stats.h"
#include "fem/records.h"
#include "protocol/monitor.h"
#include "protocol/runner.h"

namespace rockcreep::fem {

using protocol::ends_run;
using protocol::plan_stage;
using protocol::SpecimenState;
using protocol::StageEnd;
using protocol::StagePlan;
using protocol::StepOutcome;

class StageMonitor {
 public:
  // t0: time at the start of the stage; axial, lateral: strains then.
  StageMonitor(const StagePlan &plan, const Solver &solver, double t0, double axial, double lateral)
      : plan_(plan),
        monitor_(plan, t0, axial, solver.stable_strain_rate),
        t_{t0},
        axial_{axial},
        lateral_{lateral} {}

  // Records the step and says what follows it (protocol::StageMonitor::after_step); sets result.status,
  // t_f and the peak accordingly.
  StageEnd after_step(const StepOutcome &s, Result &result) {
    t_.push_back(s.time), axial_.push_back(s.axial_strain), lateral_.push_back(s.lateral_strain);
    const StageEnd e = monitor_.after_step(s);
    if (plan_.strain_control)
      result.peak_axial_stress = std::max(result.peak_axial_stress, monitor_.peak_axial_stress());
    record(result);
    return e;
  }

  // The engine found no equilibrium (3D) or the integrator gave up (0-D) at time t: the specimen failed.
  StageEnd fail(double t, Result &result) {
    const StageEnd e = monitor_.fail(t);
    record(result);
    return e;
  }

  // The step the engine may take from t within the stage (0: the stage is over).
  double step_within(double t, double h) const { return monitor_.step_within(t, h); }

  // At the end of a hold stage: its creep rates (history_stats.h) into result.
  void finish(Result &result) const {
    if (plan_.kind != StageKind::Hold) return;
    const CreepRates r = creep_rates(t_, axial_, lateral_);
    result.min_axial_strain_rate = r.min_axial;
    result.secondary_axial_strain_rate = r.secondary_axial;
    result.min_lateral_strain_rate = r.min_lateral;
    result.secondary_lateral_strain_rate = r.secondary_lateral;
  }

 private:
  void record(Result &result) const {
    if (monitor_.status() != RunStatus::Completed) result.status = monitor_.status();
    if (std::isfinite(monitor_.time_to_failure())) result.time_to_failure = monitor_.time_to_failure();
  }

  const StagePlan plan_;
  protocol::StageMonitor monitor_;
  std::vector<double> t_, axial_, lateral_;
};

}  // namespace rockcreep::fem
