// Loaders for the seed study's tabulated numbers (validation/data/seed/): the reference results stated in
// its text and its Table 1 (PSC sensitivity schemes). Values are converted to SI on load.
#pragma once

#include <string>
#include <vector>

#include "validation/csv.h"

namespace rockcreep::validation {

// One row of reference_results.csv.
struct ReferenceResult {
  std::string quantity;   // e.g. axial_creep_strain_rate
  std::string condition;  // e.g. "70% UCS"
  std::string text;       // the value field as written (some are words, e.g. "none (...)")
  bool numeric = false;   // whether `text` is a number
  double value = 0;       // as written, in `unit`
  std::string unit;       // as written: MPa, GPa, 1/s, -
  double value_si = 0;    // value in SI (Pa, 1/s, -)
  std::string source;     // lab or seed_dem
};

struct ReferenceResults {
  std::vector<std::string> provenance;
  std::vector<ReferenceResult> rows;
  // The row with this quantity and condition; throws CsvError when absent.
  const ReferenceResult &find(const std::string &quantity, const std::string &condition) const;
};

ReferenceResults load_reference_results(const std::string &path);

// One PSC sensitivity scheme of the seed's Table 1 (each run at 70% of UCS).
struct PscScheme {
  int scheme = 0;
  double activation_stress = 0;  // Pa (sigma_a)
  double beta1 = 0;              // m/s
  double beta2 = 0;              // -
};

struct Table1 {
  std::vector<std::string> provenance;
  std::vector<PscScheme> schemes;
};

Table1 load_table1(const std::string &path);

// Multiplier from a unit as written in the data files to SI; throws CsvError for an unknown unit.
double si_factor(const std::string &unit);

}  // namespace rockcreep::validation
