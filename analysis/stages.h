// Per-stage summaries of a run's history table, the same for the DEM and the FEM (summary.json's
// `stages` and `fem_stages` lists carry them with identical keys).
#pragma once

#include <string>
#include <vector>

#include "analysis/creep.h"

namespace rockcreep::analysis {

// A history table in rock-mechanics signs (compression and shortening positive, dilation negative), one
// entry per sample, in time order.
struct History {
  // s: the time in which stage durations and rates are measured: creep time for the DEM (its ramps take
  // none), time for the FEM and the lab.
  std::vector<double> time;
  std::vector<int> stage;                                               // index into the protocol
  std::vector<double> axial_stress;                                     // Pa
  std::vector<double> confining_stress;                                 // Pa
  std::vector<double> axial_strain, lateral_strain, volumetric_strain;  // -
  // The damage measure: the FEM's mean damage, the DEM's broken-bond fraction (bonds broken since the
  // specimen was bonded / bonds installed). Empty if there is none.
  std::vector<double> damage;

  std::size_t size() const { return time.size(); }
  // Throws std::invalid_argument naming the column that is not as long as `time`.
  void check() const;
};

// What the protocol says of a stage.
struct StageInfo {
  std::string name;
  std::string kind;  // "confine", "ramp", "hold", "unload"
  bool hold = false;
};

struct StageSummary {
  int index = 0;
  std::string name, kind;
  int samples = 0;
  double start_time = 0, end_time = 0;  // s (History::time); duration = end - start
  double axial_stress_start = 0, axial_stress_end = 0, confining_stress_end = 0;  // Pa
  double axial_strain_start = 0, axial_strain_end = 0;
  double lateral_strain_start = 0, lateral_strain_end = 0;
  double volumetric_strain_start = 0, volumetric_strain_end = 0;
  double damage_start = 0, damage_end = 0;
  // Holds only:
  bool hold = false;
  bool failed = false;          // the run failed in this stage
  double time_to_failure = -1;  // s from the stage's start; -1 unless it failed
  CreepRates rates;
  TurningPoint turning;
  std::vector<GrowthPoint> damage_growth;  // vs t/t_f, holds that failed (and have a damage measure)
};

// One summary per stage that has samples, in protocol order. failed_stage (-1: none) is the stage the run
// failed in; t_f (s from that stage's start, -1: unknown) is the engine's time to failure, or else the
// time of the stage's last sample (time_to_failure below).
std::vector<StageSummary> summarize_stages(const History &h, const std::vector<StageInfo> &stages,
                                           int failed_stage, double t_f);

// The time from the start of `stage` to its last sample: t_f of a run that failed in that stage.
// -1 if the stage has no sample.
double time_to_failure(const History &h, int stage);

// The history without the samples of `stage` at t_f or later (time from the stage's start, to 1e-9
// relative): a DEM hold that fails ends with the collapse, sampled at t_f (creep time stands still while
// equilibrium is lost), which is the broken specimen rather than creep. A stage left with no samples
// keeps them all.
History before_collapse(const History &h, int stage, double t_f);

}  // namespace rockcreep::analysis
