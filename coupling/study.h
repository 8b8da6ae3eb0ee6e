// Study files: a base case plus what varies, expanded into named cases (coupling/README.md, "Studies").
//
//   name: xu2024
//   base: ../cases/ucs.yaml            # a case file, or an inline case mapping
//   ucs_case: ucs                      # the entry whose UCS result sets `ucs` of the cases that use "x UCS"
//   seeds: [1]                         # packing seeds of every entry that gives none
//   quick: quick.yaml                  # the study that `rockcreep study --quick` runs instead
//   cases:
//     - name: ucs                      # the base case as it is
//     - name: triaxial_{p}             # {p}: the value of p as written, without its unit
//       vary: {p: [5 MPa, 10 MPa]}     # one case per value (several lists: every combination)
//       protocol:                      # replaces the base case's protocol
//         - confine: {pressure: $p}    # $p: the value, as if the case file said it here
//         - ramp: {axial_strain_rate: 0.5 1/s, post_peak_fraction: 0.7}
//     - name: creep_{level%}           # {level%}: 100 x the value's number ("0.7 UCS" -> 70)
//       vary: {level: [0.7 UCS, 0.8 UCS]}
//       protocol: [{ramp: {axial_stress: $level}}, {hold: {until: failure}}]
//     - name: scheme_{scheme}
//       rows: [{scheme: 1, beta2: 15}, {scheme: 2, beta2: 18}]   # one case per row
//       set: {material.psc.beta2: $beta2}                          # case keys, dotted
//       seeds: [1, 2, 3]               # one case per seed; names get _s<seed> when there are several
//
// Every key is checked as a case file's are (coupling/schema.h): an error names the study file, the line
// and the key. Every expanded case is a case file that `rockcreep check` accepts.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "coupling/case.h"

namespace rockcreep::coupling {

// One case of a study.
struct StudyCase {
  std::string name;       // unique within the study; the name of its run folder
  std::size_t entry = 0;  // index into the study's `cases` list
  std::uint64_t seed = 0;
  bool seed_given = false;  // seed set by `seeds` (else the base case's)
  // The variables of this case: name -> index of the row (`rows`) or of the value (`vary`).
  std::map<std::string, std::size_t> choice;
  std::map<std::string, std::string> values;  // name -> value as written, for reports
  Case resolved;          // as expanded; "x UCS" refers to the base case's `ucs` (or reference_ucs)
  bool uses_ucs = false;  // its protocol gives stresses as fractions of UCS
  // Cases whose UCS result (their mean) sets this case's `ucs`: the study's UCS cases of the same seed,
  // or all of them when none has this seed. Empty: the case keeps its own `ucs`.
  std::vector<std::size_t> ucs_sources;
};

struct Study {
  std::string name;
  std::filesystem::path file;
  std::filesystem::path quick;           // empty: no quick variant
  std::string ucs_case;                  // the `cases` entry whose results give the UCS; empty: none
  std::vector<std::string> entry_names;  // each entry's `name` as written
  std::vector<StudyCase> cases;
  // What expansion reads again for each case (yaml-cpp nodes are shared, so each case is built from a
  // fresh parse).
  std::string text;
  std::filesystem::path base_file;  // empty: the base case is inline
  std::string base_text;
};

// Reads, expands and checks a study file; throws CaseError ("<file>:<line>: <key>: <what>").
Study load_study(const std::filesystem::path &file);
Study parse_study(const std::string &yaml, const std::filesystem::path &file);

// The case with `ucs` set to `ucs` (Pa): every "x UCS" of its protocol then refers to it.
Case resolve_with_ucs(const Study &study, const StudyCase &c, double ucs);

// Markdown documentation of the study keys.
void print_study_keys(std::ostream &os);

}  // namespace rockcreep::coupling
