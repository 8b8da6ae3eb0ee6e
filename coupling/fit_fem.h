// `rockcreep fit-fem`: the FEM's viscoplastic-damage law (fem/LAW.md) fitted to DEM run folders on the
// 0-D material-point driver, with PETSc TAO (POUNDERS), and checked on held-out runs.
//
// What is fitted, in this order:
//   1. elastic constants from the ramps: E and nu are the tangent values over the middle of each run's
//      loading ramp (samples with axial stress between 30% and 70% of the way from the ramp's start to
//      its target; analysis::fit_line), averaged over the fitted runs;
//   2. the creep, dilatancy and damage keys (default: creep_rate, stress_sensitivity or creep_exponent,
//      dilatancy, primary_modulus, primary_viscosity, damage_rate, damage_exponent, damage_power, and
//      pressure_sensitivity when a fitted run is confined) by least squares on each run's hold:
//        - ln(t_f,FEM / t_f,DEM) / ln 1.25                                  (a 25% miss is 1)
//        - at t/t_f = 0.1, 0.2, ..., 0.9 of each engine's own t_f:
//            ln(creep strain FEM / DEM) / ln 1.25, axial strain since the hold's start;
//            ln(dilation FEM / DEM) / ln 1.5, minus the lateral strain since the hold's start;
//            (d_FEM - d_DEM) / damage_tolerance of the damage measures: d_DEM = bonds broken since the hold's
//            start / bonds broken in the hold before the collapse, d_FEM = damage grown since the hold's
//            start / damage grown by the FEM's failure (both run from 0 to 1 at failure: the DEM fails at a
//            broken fraction that falls with stress, which one critical damage cannot; only the shape
//            of damage growth is compared);
//        - ln(minimum axial rate FEM / DEM) / ln 1.5 (analysis::creep_rates on both).
//      A hold that did not fail in the DEM is compared at fractions of its duration, with a penalty
//      ln(duration / t_f,FEM) / ln 1.25 if the FEM fails within it.
//   Parameters move in ln (positive keys) or linearly (thresholds, dilatancy, pressure sensitivity) within
//   physical bounds; keys not fitted keep the starting material's values and are listed as held.
//   3. uncertainty: the Jacobian of the residuals at the optimum (central differences), its SVD (Eigen):
//      covariance s^2 V S^-2 V^T with s^2 = max(1, |r|^2 / (m - n)) (residuals are in tolerances: a
//      scatter below one is no better known than one), standard errors, correlations, and the singular
//      directions the data do not determine: singular value < 0.1 (a step of one scaled unit along it,
//      a factor e for ln-keys, moves the residuals by less than a tenth of a tolerance) or < 1e-3 of the
//      largest. A key is determined when its standard error is at most 1 scaled unit and it has no
//      large part in such a direction.
//   4. predictions: every --predict run is simulated with the fitted law; the record gives the error of
//      t_f and the ratio of the minimum and secondary rates to the DEM's, per run.
//   5. a 3D confirmation: the FEM cylinder (fem::run, frictionless ends, fem.mesh of the run's case with
//      `refinements_3d`) on the first fitted run, against the 0-D driver's t_f and rates.
// The output is a material file: the first fitted run's material with the fitted `fem:` block and a
// `fem_fit:` record of all of the above.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "analysis/stages.h"
#include "coupling/case.h"
#include "fem/records.h"

namespace rockcreep::coupling {

// A DEM run folder as the fit sees it (case.yaml, histories.h5 /dem, summary.json).
struct DemCurve {
  std::filesystem::path dir;
  std::string name;
  Case c;                          // the run's resolved case
  analysis::History history;       // creep time; damage = broken-bond fraction
  int bonds = 0;                   // bonds installed
  int hold = -1;                   // the last hold stage with samples: the one fitted
  bool failed = false;             // the run failed in that hold
  double t_f = -1;                 // s from the hold's start
  double duration = 0;             // s: t_f, or the hold's length
  double sigma1 = 0, sigma3 = 0;   // Pa, the hold's axial and confining stresses
  analysis::StageSummary summary;  // of the hold
};

// Reads a run folder; throws UsageError naming the folder and what is missing or unusable.
DemCurve load_dem_run(const std::filesystem::path &dir);
// The same from a history in memory (time: the DEM's creep time; damage: broken-bond fraction); `failed`:
// the run failed (in its last hold), t_f its engine's time to failure (-1: from the samples).
DemCurve dem_curve(const std::filesystem::path &dir, const Case &c, analysis::History history, int bonds,
                   bool failed, double t_f);

struct FitFemOptions {
  std::vector<std::filesystem::path> runs;     // fitted
  std::vector<std::filesystem::path> predict;  // held out
  std::filesystem::path out;                   // the material file
  std::vector<std::string> parameters;         // fem.* keys to fit; empty: the default set
  // The law's forms (fem.stress_law, fem.damage_law); empty: the first run's material's.
  std::string stress_law, damage_law;
  int max_evaluations = 400;
  // The tolerance of the damage-shape residuals (0: left out). The DEM's crack fraction and the law's
  // damage are different measures: their shapes differ (cracks grow nearly steadily in a DEM hold,
  // Kachanov damage accelerates), so a tight tolerance trades t_f and rates for that shape.
  double damage_tolerance = 1.0;
  bool confirm_3d = true;
  int refinements_3d = 1;
  std::function<void(const std::string &)> log;
};

struct FittedParameter {
  std::string key;              // e.g. fem.creep_rate
  bool fitted = false;          // false: held at the starting value
  std::string why_held;         // when not fitted
  bool log_scale = true;        // moved in ln (else linearly)
  double material = 0;          // SI, in the first run's material
  double start = 0, value = 0;  // SI: after the start estimates (a held key keeps its start), fitted
  double error = 0;             // standard error in the scaled unit (ln for log_scale keys)
  bool determined = true;
};

struct CurveComparison {
  std::string name;
  bool fitted = true;
  double sigma1 = 0, sigma3 = 0;
  double dem_t_f = -1, fem_t_f = -1;  // s; -1: did not fail
  double dem_min_rate = 0, fem_min_rate = 0;
  double dem_secondary_rate = 0, fem_secondary_rate = 0;
  double dem_secondary_lateral = 0, fem_secondary_lateral = 0;
  double rms_log_strain = 0;  // RMS of ln(creep strain FEM / DEM) at t/t_f = 0.1 ... 0.9
};

struct FitFemResult {
  fem::Material material;
  std::vector<FittedParameter> parameters;
  std::vector<CurveComparison> curves;  // fitted, then held out
  std::vector<double> singular_values;
  std::vector<std::string> undetermined;         // singular directions, in words
  std::vector<std::vector<double>> correlation;  // among the fitted parameters
  double residual_norm = 0, start_norm = 0;
  int residuals = 0, evaluations = 0;
  std::string tao_reason;
  double youngs_modulus = 0, poisson_ratio = 0;  // from the ramps
  bool confirmed_3d = false;
  CurveComparison curve_3d;   // the 3D run against the DEM (its fem_* fields from the cylinder)
  double t_f_0d_for_3d = -1;  // the 0-D driver's t_f on that run
  double wall_time = 0;
};

// An FEM run's history as the analysis layer reads it (damage: the mean damage).
struct FemHistory : fem::Observer {
  analysis::History h;
  void on_sample(const fem::HistorySample &s) override;
};

// Fits, writes opts.out (when not empty), returns what it found. UsageError for bad input.
FitFemResult fit_fem(const FitFemOptions &opts);
// The same on curves in memory (opts.runs and opts.predict are not read).
FitFemResult fit_fem(const std::vector<DemCurve> &runs, const std::vector<DemCurve> &held,
                     const FitFemOptions &opts);

}  // namespace rockcreep::coupling
