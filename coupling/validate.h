// `rockcreep validate SUITE.yaml --out DIR`: the DEM and the FEM against a user's lab data.
//
// A suite names lab datasets (validation/lab_data.h), a base case (specimen, solver settings and the
// starting material), which tests to calibrate on and which to predict, and the tolerances of the checks:
//
//   name: berea
//   title: Berea sandstone, triaxial peaks (Bernabe & Brace 1990)
//   base_case: ../cases/ucs.yaml
//   datasets:
//     berea: {file: ../data/lab/berea.csv, kind: strength, columns: {sigma3: sig3_eff_MPa, sigma1_peak:
//     sig1_eff_MPa}}
//   calibrate_on:
//     strength: {dataset: berea, sigma3_max: 12 MPa}
//   predict:
//     strength: {dataset: berea}           # the dataset's tests not calibrated on
//   calibration: {seeds: [1], free: [[dem.bond_tensile_strength, dem.bond_shear_strength]]}
//   fem_fit: {levels: [0.8, 0.9]}
//   tolerances: {ucs: 0.05, triaxial_peak: 0.1}
//
// What `validate` does, each step resumable (a second run reuses what the first finished):
//   1. calibration (coupling/calibrate.h): DIR/calibration.yaml is a calibration file made of the suite's
//      `calibration` block and targets from the calibrate_on data: the uniaxial tests' mean UCS, E and nu
//      (where the data give them), each confined test's peak (`fit: [triaxial_peaks]`), and the creep
//      tests' minimum axial rates at their stress ratios; DIR/material.yaml is the calibrated material;
//   2. DEM runs (a study, coupling/study_run.h, into DIR/runs): a uniaxial test per seed, one triaxial test
//      per confined strength test, one creep test per creep or static-fatigue test (to failure, at the
//      test's stress ratio of the specimen's own UCS when the data give one, else at its sigma1), and the
//      creep tests the FEM is fitted to (fem_fit.levels, when no creep data are calibrated on);
//   3. FEM fit (coupling/fit_fem.h) to the DEM's calibration creep runs: DIR/material_fem.yaml;
//   4. FEM predictions on the 0-D material-point driver: every strength test (a strain ramp at
//      fem_fit.strain_rate) and every creep test (at the DEM run's stress);
//   5. the checks table (DIR/checks.csv, DIR/checks.md, printed), the empirical creep laws on each engine's
//      creep set (analysis/creep_laws.h), DIR/validation.json, and the report page DIR/report/index.html
//      (report/validation.py).
// Without the FEM built, steps 3-4 are skipped and the FEM columns stay empty.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "coupling/case.h"
#include "validation/lab_data.h"

namespace rockcreep::coupling {

// Which tests of a dataset a step uses.
struct TestSelection {
  std::string dataset;
  std::vector<std::string> tests;  // ids; empty: every test that the bounds admit
  double sigma3_min = 0, sigma3_max = 1e300;
  int line = 0;
};

struct SuiteDataset {
  std::string name;
  std::filesystem::path file;
  validation::LabData data;
  // What the rate columns of a creep dataset are: the minimum rates (default) or the secondary (steady)
  // rates; the engines' rates of the same kind are compared with them.
  bool secondary_rates = false;
  // Creep curves: each test's creep stage as a summary (in data.summaries) and its time of the minimum
  // rate (s from the stage's start).
  std::map<std::string, double> curve_time_of_minimum;
};

struct SuiteTolerances {
  double ucs = 0.02;                        // relative
  double youngs_modulus = 0.03;             // relative
  double poisson_ratio = 0.02;              // absolute
  double triaxial_peak = 0.10;              // relative, each peak
  double friction_angle = 0.0523598775598;  // rad, absolute
  double cohesion = 0.25;                   // relative
  double creep_rate_factor = 2;             // axial rate within this factor
  double lateral_rate_factor = 3;           // lateral rate within this factor
  double time_to_failure_factor = 3;        // t_f within this factor
  double monkman_grant_factor = 3;          // Monkman-Grant constant within this factor of the lab's
  double monkman_grant_spread = 0.5;        // decades: the product's scatter over the levels
  double semi_log_slope = 0.3;              // relative, the slope of log10 rate against sigma1
};

struct ValidationSuite {
  std::string name, title;
  std::filesystem::path file;
  std::filesystem::path base_case_file;
  Case base;
  std::filesystem::path quick;  // the suite `--quick` runs instead; empty: none
  std::vector<SuiteDataset> datasets;
  std::vector<TestSelection> calibrate_strength, calibrate_creep, predict_strength, predict_creep;
  double uniaxial_up_to = 0;         // Pa: strength tests confined at most this much count as uniaxial
  std::string calibration_yaml;      // the `calibration` block as written
  std::vector<std::uint64_t> seeds;  // of the DEM runs; default: the calibration's first seed
  // FEM fit
  std::vector<double> fem_levels = {0.8,
                                    0.9};  // creep levels (x UCS) the FEM is fitted to without creep data
  std::string stress_law, damage_law;
  int fem_max_evaluations = 120;
  double damage_tolerance = 1.0;
  bool fem_confirm_3d = false;
  double fem_strain_rate = 1e-5;  // 1/s, the FEM's strength tests
  // DEM runs
  double ramp_rate = 0.5;                         // 1/s of mechanical time, the DEM's strength ramps
  double creep_max_duration = 1000 * 31557600.0;  // s, a creep hold without a run-out time in the data
  SuiteTolerances tol;
  int jobs = 2;
};

// Reads and checks a suite and its datasets; throws CaseError ("<file>:<line>: <key>: <what>") for the
// suite, validation::CsvError for a data file.
ValidationSuite load_suite(const std::filesystem::path &file);

struct ValidateOptions {
  std::filesystem::path out;
  int jobs = 0;               // 0: the suite's
  std::filesystem::path exe;  // this rockcreep (its DEM runs are child processes)
  bool quick = false;         // recorded
  std::function<void(const std::string &)> log;
  std::ostream *study_log = nullptr;  // the study's progress lines
  const std::atomic<bool> *stop = nullptr;
};

struct ValidationCheck {
  std::string group, quantity, test, unit;
  std::optional<double> lab, dem, fem;  // in `unit`
  std::string dem_error, fem_error, tolerance;
  std::optional<bool> dem_pass, fem_pass;
  std::string status;  // pass, fail, not reached, not run, info
  std::string note;
};

struct ValidationOutcome {
  std::vector<ValidationCheck> checks;
  int passed = 0, failed = 0, not_reached = 0, not_run = 0;              // rows, by status
  int dem_checked = 0, dem_passed = 0, fem_checked = 0, fem_passed = 0;  // each engine's verdicts
  int exit_status = 0;  // 0 every step ran (whatever the checks say), 1 stopped or a step failed
};

// Runs the suite into opts.out. UsageError for a bad --out; runtime failures are logged and give
// exit_status 1.
ValidationOutcome validate(const ValidationSuite &suite, const ValidateOptions &opts);

// The checks as a fixed-width text table (what `validate` prints).
std::string checks_table(const std::vector<ValidationCheck> &checks);

}  // namespace rockcreep::coupling
