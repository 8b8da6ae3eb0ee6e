// Pillar estimates: a case file with `structure: {type: pillar, ...}` runs the calibrated FEM law on a
// square or round pillar between a rigid roof and floor (the FEM's prism with rigid, frictional platens;
// fem/STRUCTURES.md "Pillars"; keys in coupling/README.md "Structures").
//
//   name: pillar_400m
//   structure: {type: pillar, shape: square, width: 8 m, height: 4 m, platen_friction: 0.5,
//               extraction_ratio: 0.5}
//   in_situ: {sigma_v: 10 MPa}
//   material: ../materials/xu2024_sandstone_fem_fit.yaml
//   protocol:
//     - excavate: {duration: 30 d}      # the rooms are mined: the pillar stress rises to its final value
//     - hold: {duration: 10 yr}
//   output: {fields_at: [1 yr], report_times: [30 d, 1 yr, 10 yr]}
//
// `rockcreep run` writes case.yaml, run.log, history.csv (pillar stress, shortening, bulge, damaged zone
// per step), summary.json, fields/ (ParaView) and estimate.png.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "coupling/estimate.h"
#include "fem/config.h"

namespace rockcreep::coupling {

struct PillarEstimate {
  std::string name;
  std::filesystem::path file;
  std::string text;  // the case file as given
  std::string shape = "square";
  double width = 0, height = 0;  // m
  double friction = 0.5;         // Coulomb coefficient at the roof and the floor
  bool bonded = false;           // ends welded to the roof and the floor
  double sigma_v = 0;            // Pa, vertical in-situ stress
  double extraction_ratio = 0;   // area mined around the pillar over the whole area (tributary area)
  double pillar_stress = 0;      // Pa, mean vertical stress the pillar carries once mined
  std::string material_name;
  std::filesystem::path material_file;
  std::vector<double> field_times, report_times;  // s from the start of the excavation
  std::vector<std::string> stage_names;           // the case's stages, in order
  std::vector<int> case_stage;  // per stage of config.protocol: its stage in the case (holds are
                                // split at field_times, where the FEM writes fields)
  fem::Config config;
};

// True when the YAML file is a structure case whose structure.type is `pillar`.
bool is_pillar_file(const std::filesystem::path &file);

// Reads and checks a pillar case; throws CaseError ("<file>:<line>: <key>: <what>").
PillarEstimate load_pillar(const std::filesystem::path &file);
PillarEstimate parse_pillar(const std::string &yaml, const std::filesystem::path &file);

// Runs the pillar into opts.out; returns the exit status as run_estimate does.
int run_pillar(const PillarEstimate &p, const EstimateOptions &opts);

// Markdown documentation of the pillar keys.
void print_pillar_keys(std::ostream &os);

}  // namespace rockcreep::coupling
