// One hold stage of two histories side by side (the DEM's and the FEM's of a paired run): the numbers
// `rockcreep pair` writes to comparison.json. Ratios are b / a (FEM / DEM). A DEM history should come
// without its collapse (analysis::before_collapse).
//   - t_f and the creep rates of analysis/creep.h on each history;
//   - RMS of ln(creep strain b / creep strain a) over t/T = 0.1, 0.2, ..., 0.9 (T: each history's own t_f,
//     or the hold's duration when it did not fail), axial and lateral (creep strain: the change since
//     the hold's start; lateral as dilation), so a difference of shape shows apart from one of t_f;
//   - the volumetric turning point of each, also as a fraction of its T;
//   - the damage measure of each at t/T = 0, 0.05, ..., 1 (the change since the hold's start).
#pragma once

#include <vector>

#include "analysis/creep.h"
#include "analysis/stages.h"

namespace rockcreep::analysis {

// A stage's samples at distinct times (the first of equal ones), from its start: time, creep strain
// (axial strain since the start), dilation (minus the lateral strain since the start), volumetric strain
// and damage since the start.
struct HoldSeries {
  std::vector<double> t, axial, dilation, volumetric, damage;
};
HoldSeries hold_series(const History &h, int stage);

struct HoldComparison {
  int stage = -1;
  bool failed_a = false, failed_b = false;
  double t_f_a = -1, t_f_b = -1;  // s from the hold's start; -1: did not fail
  double duration_a = 0, duration_b = 0;
  CreepRates rates_a, rates_b;
  double rms_log_axial = 0, rms_log_lateral = 0;
  TurningPoint turning_a, turning_b;
  std::vector<double> fractions, damage_a, damage_b;
};

// t_f_a, t_f_b: each engine's time to failure in that stage (-1: it did not fail there).
HoldComparison compare_holds(const History &a, const History &b, int stage, double t_f_a, double t_f_b);

}  // namespace rockcreep::analysis
