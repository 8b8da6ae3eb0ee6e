// The case file: one YAML schema shared by the DEM and the FEM.
//
//   name: ucs
//   engine: dem                       # dem | fem | both
//   specimen: {shape: cylinder, diameter: 50 mm, height: 100 mm, resolution: 1, seed: 1}
//   material: ../materials/xu2024_sandstone.yaml   # or an inline mapping
//   protocol:
//     - confine: {pressure: 10 MPa}
//     - ramp: {axial_strain_rate: 0.05 1/s, post_peak_fraction: 0.7}
//     - ramp: {axial_stress: 0.7 UCS, rate: 1 MPa/s}
//     - hold: {duration: 4 h}         # or {until: failure, max_duration: 10 d}
//     - unload: {axial_stress: 0.5 UCS, rate: 1 MPa/s}
//   dem: {genesis: {...}, solver: {...}}   # dem::Genesis, dem::Solver fields by name
//   fem: {mesh: {...}, solver: {...}}      # fem::Mesh, fem::Solver fields by name
//   output: {snapshots: 5}
//
// Every key is declared once in case.cc's tables; `rockcreep case-keys` prints them (type, unit, range,
// default, meaning).
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "coupling/schema.h"
#include "dem/config.h"
#include "fem/config.h"
#include "protocol/stage.h"

namespace rockcreep::coupling {

enum class Engine { Dem, Fem, Both };
const char *to_string(Engine e);
bool runs_dem(Engine e);
bool runs_fem(Engine e);

enum class StageType { Confine, RampStrain, RampStress, HoldDuration, HoldUntilFailure, Unload };
const char *yaml_name(StageType t);  // "confine", "ramp", "hold", "unload"

// One protocol stage: its form in the case file and the stage both engines run (protocol/stage.h).
struct StageSpec {
  StageType type = StageType::RampStrain;
  protocol::Stage stage;
};

// A resolved case: every default filled in, every value in SI.
struct Case {
  std::string name;
  Engine engine = Engine::Dem;
  std::filesystem::path file;  // the case file, as given
  std::string shape = "cylinder";
  std::filesystem::path packing_file;  // empty: genesis makes the specimen
  std::string material_name;
  std::filesystem::path material_file;  // empty when the material is inline
  std::vector<StageSpec> stages;
  double ucs = 0;  // Pa, what "0.7 UCS" in this case's protocol means; 0: the material's reference_ucs
  dem::Config dem;
  fem::Config fem;
  // "<key.path>" -> text as written, for values given as UCS fractions (kept as comments in the resolved
  // file).
  std::map<std::string, std::string> notes;
  // "<key.path>" -> the file and line of its value, for every key the case and material files give
  // ("protocol[1].ramp.axial_strain_rate", "material.dem.radius_min"; "material" and each stage
  // "protocol[<k>].<kind>" too), so that what an engine refuses can be placed (runner.h).
  std::map<std::string, Place> places;
};

// Reads and checks a case file; throws CaseError ("<file>:<line>: <key>: <what>") on any bad input.
Case load_case(const std::filesystem::path &file);
// Reads a case from text; `file` names it in errors and anchors relative paths.
Case parse_case(const std::string &yaml, const std::filesystem::path &file);
// Reads a case from a parsed document (a study assembles one from its own nodes, so that errors give the
// study's lines); `file` names it in errors and anchors relative paths.
Case parse_case_node(const YAML::Node &root, const std::filesystem::path &file);

// The dotted paths of every key that takes one scalar value in a case document: the case keys
// ("specimen.diameter", "dem.solver.threads"), "material" (a material file) and "material.<key>" for
// every material key. A study's `set:` overrides these.
std::vector<std::string> case_scalar_keys();

// The resolved case as YAML (material inlined, paths absolute, SI values with units). Reading it back
// gives the same configuration.
std::string resolved_yaml(const Case &c);

// Markdown documentation of every key (case file, material file, protocol stages).
void print_case_keys(std::ostream &os);

// Reads a `material:` value (a mapping of material keys, or the path of a material file relative to
// ctx.base_dir) into c as a case would, for other readers (structure estimates); throws CaseError.
void read_case_material(const YAML::Node &node, const ReadContext &ctx, int key_line, Case &c);

// YAML input helpers for other readers (calibration files); both throw CaseError naming `file`.
YAML::Node load_yaml_text(const std::string &text, const std::string &file);
std::string read_input_file(const std::filesystem::path &path, const std::string &file, int line,
                            const std::string &key, const std::string &what);

// Material keys by path ("dem.bond_modulus", "psc.beta1"), for tools that change a material (calibration).
// material_key returns nullptr for a path that is not a number-valued material key.
const KeySpec *material_key(const std::string &path);
std::vector<std::string> material_number_keys();
double material_value(const Case &c, const std::string &path);            // SI
void set_material_value(Case &c, const std::string &path, double value);  // SI

// Every key of the case, material and stage tables that takes a number (a quantity or an integer), with
// the range that the parser checks and `rockcreep case-keys` prints.
struct NumberKey {
  std::string path;                // "specimen.diameter", "material.dem.radius_ratio"; a stage's own key
  std::optional<StageType> stage;  // the stage form the key belongs to; none for case and material keys
  const KeySpec *spec = nullptr;
};
std::vector<NumberKey> number_keys();

}  // namespace rockcreep::coupling
