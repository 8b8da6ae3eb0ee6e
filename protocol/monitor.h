// How a stage ends, decided after every accepted step or sample by the same rules for every engine:
// failure, the post-peak end or strain limit of a strain-controlled ramp, the stability of a hold until
// failure, a stop request, the run's time limit, and the stage's own duration.
#pragma once

#include <cmath>
#include <limits>

#include "protocol/plan.h"

namespace rockcreep::protocol {

// What the engine measured at the end of one step (or sample) of the stage.
struct StepOutcome {
  double time = 0;              // s, the engine's stage clock (FEM: time; DEM ramps: mechanical time)
  double dt = 0;                // s, since the previous outcome
  double axial_stress = 0;      // Pa, compression positive
  double axial_strain = 0;      // -, shortening positive
  double lateral_strain = 0;    // -, dilation negative
  bool failed = false;          // the specimen failed (critical damage, runaway creep, no equilibrium)
  double inelastic_rate = 0;    // 1/s, largest equivalent inelastic strain rate (0 when not known)
  bool damage_growing = true;   // some damage grew over the step (true when not known)
  bool stop_requested = false;  // the user asked to stop (reduced over all ranks by the caller)
  bool at_time_limit = false;   // the step ended on the run's time limit
};

enum class StageEnd { Continue, NextStage, Failed, Stable, Stopped, TimeLimit };

// True for the outcomes that end the whole run, not only the stage (a stable hold ends only itself).
inline bool ends_run(StageEnd e) {
  return e == StageEnd::Failed || e == StageEnd::Stopped || e == StageEnd::TimeLimit;
}

class StageMonitor {
 public:
  // t0: the stage clock at the start; axial: the axial strain then. A hold until failure is stable when
  // its axial creep rate and inelastic rate stay below stable_strain_rate with no damage growing (0: never).
  StageMonitor(const StagePlan &plan, double t0, double axial, double stable_strain_rate = 0);

  // Records the step and says what follows it. Order: failure, the post-peak end or strain limit of a
  // strain-controlled stage, stability, a stop request, the time limit, the stage's duration.
  StageEnd after_step(const StepOutcome &s);
  // The engine found no equilibrium or its integrator gave up at time t: the specimen failed.
  StageEnd fail(double t);

  // The step an engine may take from t without passing the stage's end (the duration), at most h; 0 when
  // the stage is over (also when what is left is below the clock's resolution at t).
  double step_within(double t, double h) const;
  double end_time() const { return t_end_; }

  RunStatus status() const { return status_; }  // Completed while the run goes on
  // s from the stage's start to failure (failures in holds only); NaN otherwise.
  double time_to_failure() const { return t_f_; }
  double peak_axial_stress() const { return peak_; }  // Pa; -infinity before the first step
  double axial_strain_at_peak() const { return strain_at_peak_; }
  bool past_peak() const { return past_peak_; }

 private:
  StagePlan plan_;
  double t0_, t_end_, stable_rate_;
  double last_axial_;
  RunStatus status_ = RunStatus::Completed;
  double t_f_ = std::numeric_limits<double>::quiet_NaN();
  double peak_ = -std::numeric_limits<double>::infinity();
  double strain_at_peak_ = 0;
  bool past_peak_ = false;
};

}  // namespace rockcreep::protocol
