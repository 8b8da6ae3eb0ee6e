// Lab data a user brings: strength tests, creep curves, creep-test summaries and static-fatigue points, in
// the CSV schemas of validation/data/lab/README.md. Values are converted to SI once, here.
//
// A lab file is a CSV (validation/csv.h) whose comment lines say what it holds and where it comes from:
//   # kind: strength | creep_curve | creep_summary | static_fatigue
//   # source: <the original publication or lab, and how the numbers were obtained>
// and whose header names each column with its unit in brackets, `sigma3 [MPa]` (`sigma3_MPa` reads the
// same). Columns may come in any order; optional columns may be left out or left empty in a row.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "validation/csv.h"

namespace rockcreep::validation {

enum class LabKind { Strength, CreepCurve, CreepSummary, StaticFatigue };
const char *to_string(LabKind k);  // "strength", "creep_curve", "creep_summary", "static_fatigue"

// A conventional triaxial (or uniaxial, sigma3 = 0) compression test.
struct StrengthTest {
  std::string test;                       // id (the row's line when the file has no test column)
  double sigma3 = 0;                      // Pa, confining pressure (effective, as the specimen carries it)
  double sigma1_peak = 0;                 // Pa, peak axial stress
  std::optional<double> youngs_modulus;   // Pa
  std::optional<double> poisson_ratio;    // -
  std::optional<double> sigma1_residual;  // Pa, post-peak residual axial stress
  int line = 0;
};

// One sample of a creep curve; a file may hold several tests and stages.
struct CreepCurveSample {
  double time = 0;                // s, from the start of the test
  double axial_strain = 0;        // -, shortening positive
  double lateral_strain = 0;      // -, dilation negative; NaN when the file has no lateral strain
  double sigma1 = 0, sigma3 = 0;  // Pa
  int stage = 0;
  int line = 0;
};
struct CreepCurve {
  std::string test;
  std::vector<CreepCurveSample> samples;  // in time order
};

// One creep test as its published summary: rates and whether (and when) it failed.
struct CreepSummary {
  std::string test;
  double sigma1 = 0, sigma3 = 0;       // Pa
  std::optional<double> stress_ratio;  // -, sigma1 (or the deviatoric stress, as the source says) / strength
  std::optional<double> min_axial_rate;    // 1/s
  std::optional<double> min_lateral_rate;  // 1/s, dilation rate (positive when the specimen dilates)
  std::optional<double> time_to_failure;   // s, when it failed
  std::optional<double> no_failure_by;     // s, when it had not failed by then (at most one of the two)
  int line = 0;
};

// Static fatigue: time to failure at a constant stress ratio.
struct StaticFatiguePoint {
  std::string test;
  double stress_ratio = 0;     // -
  double sigma3 = 0;           // Pa
  double time_to_failure = 0;  // s; with `failed` false, the time the test ran without failing (a run-out)
  bool failed = true;
  int line = 0;
};

struct LabData {
  std::string path;
  LabKind kind = LabKind::Strength;
  std::string source;                   // the `# source:` line (or the first `# ... source ...:` line)
  std::vector<std::string> provenance;  // every comment line
  std::vector<StrengthTest> strength;
  std::vector<CreepCurve> curves;
  std::vector<CreepSummary> summaries;
  std::vector<StaticFatiguePoint> fatigue;
};

// A column of a schema: its name, the dimension its unit must have, and whether a file must give it.
struct LabColumn {
  std::string name;
  std::string dimension;  // "stress", "time", "rate", "strain", "ratio", "text", "integer"
  bool required = false;
  std::string meaning;
};
const std::vector<LabColumn> &lab_schema(LabKind kind);

// Options for files that do not follow the schema's names: `kind` when the file has no `# kind:` line,
// `columns` maps a schema name to the file's header (which still carries its unit).
struct LabReadOptions {
  std::optional<LabKind> kind;
  std::map<std::string, std::string> columns;
};

// Reads and checks a lab file; throws CsvError "<file>:<line>: column '<name>': <what was expected>" for
// malformed or inconsistent data (a missing column or unit, a unit of the wrong kind, a peak below the
// confinement, a creep curve going back in time, a summary that both failed and did not, ...).
LabData read_lab_data(const std::string &path, const LabReadOptions &options = {});
LabData parse_lab_data(const std::string &text, const std::string &path, const LabReadOptions &options = {});

// The factor that converts a value in `unit` to SI for `dimension`; nullopt when the unit is not one of
// that dimension's (the README lists them).
std::optional<double> lab_unit_factor(const std::string &dimension, const std::string &unit);

}  // namespace rockcreep::validation
