// `rockcreep calibrate`: DEM micro-parameters to lab strength targets, then PSC parameters to creep
// targets, written out as a material file.
//
// A calibration file names a base case (its specimen, material and solver settings; its protocol is
// replaced), the packing seeds, the free micro-parameters and the targets:
//
//   name: xu2024_sandstone_calibrated
//   base_case: ../cases/ucs.yaml
//   seeds: [1, 2, 3]
//   free: [[dem.contact_modulus, dem.bond_modulus], [dem.contact_kratio, dem.bond_kratio],
//          [dem.bond_tensile_strength, dem.bond_shear_strength], dem.bond_friction_angle]
//   start: {dem.bond_friction_angle: 40 deg}
//   targets: {ucs: 47.27 MPa, youngs_modulus: 12.4 GPa, poisson_ratio: 0.29, friction_angle: 35 deg}
//   confinements: [5 MPa, 10 MPa]
//   creep: {levels: [0.7, 0.8, 0.9], axial_rates: [5.79e-9 1/s, 3.32e-8 1/s, 1.10e-7 1/s]}
//
// Strength step. A free parameter is one material key or a list of keys moved together by one factor (so
// their ratio stays). Each evaluation runs, for every seed, a uniaxial test and one triaxial test per
// confinement on that seed's packing (genesis steps 1-2, once: they do not depend on the micro-parameters,
// so every evaluation builds the specimens a fresh run builds) and takes means over the seeds: UCS, E and
// nu at 50% of the peak, the friction angle of the Mohr-Coulomb line through (0, UCS) and each seed's
// peaks (mean over the seeds), and the tensile share of the cracks formed up to the uniaxial peak. Residuals
// are the misses divided by their tolerances (UCS and E as ln(value/target) / ln(1 + tolerance), the
// share's in a transformed measure, see tensile_share_residual), so |r| <= 1 for every target is success.
//
// The optimiser (coupling/least_squares.h) is a trust-region Levenberg-Marquardt on those residuals with
// a Jacobian from one forward difference per free parameter at the start (on the first
// optimizer.jacobian_seeds seeds: the same seeds make differences smooth) and Broyden rank-one updates
// after every step; every step costs one evaluation. With more seeds than optimizer.coarse_seeds, a first
// phase fits the mean of the first coarse_seeds seeds (a third of the cost per evaluation with one seed of
// three); the second, on every seed, starts from its best point with its Jacobian, so it usually needs
// one or two evaluations. With optimizer.small_specimen, a phase 0 before them fits every seed on smaller
// specimens (packings of their own; a test costs about as much as the specimen has balls) and hands its
// best point and Jacobian on: the small specimens are softer and weaker than the default one, but they
// respond to the micro-parameters in much the same way, so the phases on the base specimen correct the
// offset in a few steps. Phase 0 can begin with a Latin-hypercube design about the start
// (optimizer.small_design), whose linear fit gives its first Jacobian (linear_fit_slopes). Multiplicative
// keys (moduli, strengths, ratios) move in log space, angles in radians (a trust-region unit of 0.25 rad
// against 1 in ln). The best evaluation is the result.
//
// Creep step (optional): with the calibrated micro-parameters, creep at `levels` x the specimen's own UCS
// (the calibrated mean) until failure; residuals log(rate/target)/log(rate_factor) on the secondary axial
// rates. Creep time scales exactly as 1/beta1, so beta1 is solved in closed form for any beta2 (and
// sigma_a, if free) and the optimiser works on the others, as the seed advises: sigma_a first, then beta1
// and beta2.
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

namespace rockcreep::coupling {

struct FreeParameter {
  std::vector<std::string> keys;  // material key paths moved together ("dem.bond_modulus")
  bool additive = false;          // angles: x = value; otherwise x = ln(value / start)
  double lo = 0, hi = 0;          // bounds on each key's value (SI)
  std::string name() const;       // "dem.contact_modulus+dem.bond_modulus"
};

struct CalibrationSpec {
  std::string name;
  std::filesystem::path file;
  std::filesystem::path base_case_file;
  Case base;  // the base case, start overrides applied
  std::vector<std::uint64_t> seeds;
  std::vector<FreeParameter> free;
  std::map<std::string, double> start;  // material keys the file's `start` sets (SI)
  // Strength targets (SI; friction angle in rad). tensile_share < 0: not a target.
  double ucs = 47.27e6, youngs_modulus = 12.4e9, poisson_ratio = 0.29, friction_angle = 0.6108652381980153;
  double tensile_share = -1;
  // The targets the residuals hold (`fit`; default: all four, and the tensile share when it is a target).
  // One left out is still measured and recorded: a suite that calibrates on the UCS alone predicts the
  // others.
  bool fit_ucs = true, fit_youngs_modulus = true, fit_poisson_ratio = true, fit_friction_angle = true;
  // `fit: [triaxial_peaks]`: each lab peak of targets.triaxial is a target of its own, the DEM's peak at
  // that confinement (which then joins `confinements`), within tol_triaxial_peak (relative).
  bool fit_triaxial_peaks = false;
  double tol_triaxial_peak = 0.05;
  std::vector<double> confinements = {5e6, 10e6};
  std::vector<std::pair<double, double>> triaxial_peaks;  // lab (sigma3, sigma1): the friction angle target
  // Tolerances: ucs and youngs_modulus relative, the others absolute.
  double tol_ucs = 0.02, tol_youngs_modulus = 0.03, tol_poisson_ratio = 0.02,
         tol_friction_angle = 0.05235987755982988;
  double tol_tensile_share = 0.05;
  int max_evaluations = 24;
  int jobs = 2;
  double jacobian_step = 0.1;
  int jacobian_seeds = 1;  // forward differences on the first N seeds (0: all)
  int coarse_seeds = 1;    // a first phase on the first N seeds until they meet the targets (0: none)
  int coarse_max_evaluations = 24;
  // Phase 0 (optional): the same fit first on smaller specimens of this size, every seed, whose best
  // point and Jacobian start the phases on the base case's specimen.
  double small_diameter = 0, small_height = 0;  // m; 0: no phase 0
  int small_max_evaluations = 30;
  // Phase 0 starts with a Latin hypercube of this many points about the start (multiplicative keys
  // within a factor e either way, angles over their bounds, a fixed seed) and goes on from the best of
  // them and the start; they count as phase 0 evaluations.
  int small_design = 0;
  // Phase 0 ends when every residual is within this many tolerances: the small specimens' offset from
  // the base specimen is of that order, so a closer fit there is not worth its evaluations.
  double small_tolerance = 3;
  double post_peak_fraction = 0.9;
  // Creep targets.
  std::vector<double> creep_levels;       // fractions of the specimen's UCS
  std::vector<double> creep_axial_rates;  // 1/s, secondary (or minimum) axial rate at each level
  bool creep_minimum_rates = false;       // creep.rate: minimum: the targets are minimum rates
  std::vector<std::string> creep_free = {"psc.beta1", "psc.beta2"};
  std::vector<std::uint64_t> creep_seeds;  // default: the first seed
  double rate_factor = 2;                  // success: every rate within this factor
  int creep_max_evaluations = 8;
  std::vector<double> creep_check_levels;  // run once on the result and recorded (e.g. where the seed's
                                           // specimen does not fail); not fitted
};

// The tensile share's residual: measured in asin(sqrt(share)), the transform that makes the binomial
// scatter of a share the same at every value, and scaled on each side of the target so that |r| = 1
// exactly at target +- tolerance. A share near 0 or 1, where it saturates over wide ranges of the
// micro-parameters, moves its residual more than a linear measure would, but by no more than its
// scatter: a few cracks more or less move it as much as they would near the target.
double tensile_share_residual(double share, double target, double tolerance);

// Reads a calibration file; throws CaseError naming file, line and key.
CalibrationSpec load_calibration(const std::filesystem::path &file);

// What one evaluation measured (means over seeds; spreads as sample standard deviations).
struct StrengthOutcome {
  double ucs = 0, youngs_modulus = 0, poisson_ratio = 0, friction_angle = 0, cohesion = 0;
  double tensile_share = 0;
  double ucs_sd = 0, youngs_modulus_sd = 0, poisson_ratio_sd = 0, friction_angle_sd = 0;
  std::vector<double> peaks;  // mean peak axial stress per confinement
  std::vector<double> seed_ucs, seed_youngs_modulus, seed_poisson_ratio, seed_friction_angle;
};

struct CreepOutcome {
  std::vector<double> axial_rates, lateral_rates, times_to_failure;  // per level, means over seeds
  std::vector<int> failed;                                           // seeds that failed, per level
};

// A creep level run once on the calibrated material (creep.check_levels), per seed.
struct CreepCheck {
  double level = 0;  // fraction of the specimen's UCS
  std::uint64_t seed = 0;
  std::string status;           // failed, stable (no bond above sigma_a), time limit
  double time_to_failure = -1;  // s, -1 if it did not fail
  double creep_time = 0;        // s of creep time the hold ran
  double axial_rate = 0;        // secondary axial rate, 1/s
};

struct CalibrationResult {
  std::map<std::string, double> values;  // every free key's calibrated value (SI)
  StrengthOutcome strength;              // of the best evaluation
  bool strength_fitted = false;          // false: no free micro-parameters (strength only measured)
  bool strength_met = false;
  int evaluations = 0;                            // on every seed
  int jacobian_evaluations = 0;                   // forward differences on optimizer.jacobian_seeds seeds
  int coarse_evaluations = 0;                     // of the first phase, on optimizer.coarse_seeds seeds
  int small_evaluations = 0;                      // of phase 0, on the small specimens (every seed)
  std::optional<StrengthOutcome> small_strength;  // phase 0's best evaluation
  std::optional<CreepOutcome> creep;
  bool creep_met = false;
  std::vector<CreepCheck> creep_checks;
  double beta1_ratio = 1;  // calibrated beta1 / the base material's
  double wall_time = 0;    // s
  Case material;           // the base case with the calibrated material
};

struct CalibrateOptions {
  std::filesystem::path out;  // material file to write
  int jobs = 0;               // 0: the spec's
  std::function<void(const std::string &)> log;
  const std::atomic<bool> *stop = nullptr;
};

// Runs the calibration and writes the material file (atomically) with a `calibration:` record.
CalibrationResult calibrate(const CalibrationSpec &spec, const CalibrateOptions &options);

// The material file text: the base material with the calibrated values and the record.
std::string calibrated_material_yaml(const CalibrationSpec &spec, const CalibrationResult &result);

}  // namespace rockcreep::coupling
