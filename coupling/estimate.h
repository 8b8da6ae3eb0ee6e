// Engineering estimates: a case file with a `structure:` section runs the calibrated FEM law on a
// structure instead of the lab cylinder (fem/structure.h; keys in coupling/README.md "Structures").
//
//   name: tunnel_600m
//   structure: {type: opening, radius: 2.5 m, domain: 20, axis: horizontal, azimuth: 0 deg}
//   in_situ: {sigma_v: 16 MPa, sigma_H: 24 MPa, sigma_h: 12 MPa}
//   material: ../materials/xu2024_sandstone_fem_fit.yaml
//   protocol:
//     - excavate: {duration: 1 d, support_pressure: 0 MPa}
//     - hold: {duration: 30 d}
//     - support: {pressure: 0.5 MPa, duration: 1 d}
//     - hold: {duration: 10 yr}
//   output: {fields_at: [30 d, 1 yr, 10 yr], report_times: [30 d, 1 yr, 10 yr]}
//
// Any other opening: `structure: {type: mesh, mesh: {file: tunnel.msh}, boundaries: {excavation: [1],
// far_field: [2], roller: [3, 4]}, points: [{name: crown, at: [0, 2.5]}]}` (a gmsh mesh, its physical
// ids given roles; the points on the excavation boundary are monitored).
//
// `rockcreep run` writes case.yaml, run.log, history.csv (wall convergence and damaged depth per step;
// type mesh: each point's convergence and displacement, the damaged and yielded area or volume),
// profiles.csv (type opening: stresses next to each wall point at every stage end), summary.json, fields/
// (ParaView) and estimate.png.
#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "coupling/schema.h"
#include "fem/config.h"
#include "fem/structure.h"

namespace rockcreep::coupling {

struct Estimate {
  std::string name;
  std::filesystem::path file;
  std::string text;                 // the case file as given
  std::string type = "opening";     // opening (log-polar, circular) | mesh (config.file_mesh)
  std::string axis = "horizontal";  // horizontal (tunnel) | vertical (shaft, borehole)
  double azimuth = 0;               // rad: from sigma_H to the tunnel axis (horizontal) or to x (vertical)
  double domain = 20;               // outer radius / radius
  double sigma_v = 0, sigma_H = 0, sigma_h = 0;  // Pa, compression positive
  std::string material_name;
  std::filesystem::path material_file;
  std::vector<double> report_times;  // s: convergence and damaged depth reported then
  fem::StructureConfig config;
  fem::MeshFileInfo mesh_info;  // type mesh, where the FEM is built: what the checks of the file found
};

// True when the YAML file has a top-level `structure:` key (then it is read by load_estimate).
bool is_estimate_file(const std::filesystem::path &file);

// Reads and checks an estimate case; throws CaseError ("<file>:<line>: <key>: <what>").
Estimate load_estimate(const std::filesystem::path &file);
Estimate parse_estimate(const std::string &yaml, const std::filesystem::path &file);

// The in-situ stress in the section's axes (continuum signs) from sigma_v, sigma_H, sigma_h, the axis
// and the azimuth.
fem::StressTensor section_stress(const Estimate &e);

struct EstimateOptions {
  std::filesystem::path out;
  bool overwrite = false;
  double max_wall_time = 0;  // s, 0: none
  std::function<void(const std::string &)> progress;
  const std::atomic<bool> *stop = nullptr;
};

// What every structure run's writer shares: rank 0 appends each message to out/run.log and passes it to
// opts.progress; a stop is asked by opts.stop or once opts.max_wall_time has passed since construction.
class StructureRunLog {
 public:
  StructureRunLog(const EstimateOptions &opts, bool root);
  void message(const std::string &m);
  bool stop_requested() const;

 private:
  const EstimateOptions &opts_;
  bool root_;
  std::chrono::steady_clock::time_point start_;
  std::ofstream log_;
};

// The start of a structure run (FEM builds; collective): rank 0 refuses a bad --out, makes the folder,
// fields/ in it and case.yaml (the case as given); every rank waits for it before writing fields.
void open_structure_folder(const EstimateOptions &opts, const std::string &case_text);

// Runs the estimate into opts.out; returns the exit status (0 done, 1 failed to run or stopped; a bad
// case or folder throws before anything is written).
int run_estimate(const Estimate &e, const EstimateOptions &opts);

// "30 s", "4.2 d", "1.5 yr": a time for people.
std::string time_label(double seconds);

// The fem.solver keys of the structure cases (openings, meshes, pillars); `solver` makes the Binding<T>
// of a fem::Solver field, `ramp_stages` names the stages min_steps_per_ramp applies to.
template <class T, class SolverBinding>
std::vector<Key<T>> structure_solver_keys(SolverBinding solver, const std::string &ramp_stages) {
  using D = Dimension;
  return {
      quantity<T>("fem.solver.initial_timestep", D::Time, Range::positive(), "1 s",
                  "first time step of each stage", solver(&fem::Solver::initial_timestep)),
      quantity<T>("fem.solver.max_timestep", D::Time, Range::positive(), "30 d", "largest time step",
                  solver(&fem::Solver::max_timestep)),
      quantity<T>("fem.solver.min_timestep", D::Time, Range::positive(), "1 ms",
                  "a step that will not converge at this size: the structure has collapsed",
                  solver(&fem::Solver::min_timestep)),
      number<T>("fem.solver.max_inelastic_increment", Range::positive(), kEngine,
                "cap on the equivalent inelastic strain per step",
                solver(&fem::Solver::max_inelastic_increment)),
      number<T>("fem.solver.max_damage_increment", Range::open(0, 1), kEngine,
                "cap on the damage increment per step", solver(&fem::Solver::max_damage_increment)),
      number<T>("fem.solver.newton_tolerance", Range::open(0, 1), kEngine, "relative Newton residual",
                solver(&fem::Solver::newton_tolerance)),
      integer<T>("fem.solver.min_steps_per_ramp", Range::closed(1, 100000), kEngine,
                 ramp_stages + " take at least this many steps", solver(&fem::Solver::min_steps_per_ramp)),
      quantity<T>("fem.solver.max_time", D::Time, Range::positive(), kEngine, "time limit of the run",
                  solver(&fem::Solver::max_time)),
  };
}

// `keys` followed by `more`.
template <class T>
std::vector<Key<T>> joined(std::vector<Key<T>> keys, std::vector<Key<T>> more) {
  for (auto &k : more) keys.push_back(std::move(k));
  return keys;
}

// A list of times (`[30 d, 1 yr]`, or "30 d, 1 yr" in one scalar) at `key`, each >= 0 s.
std::vector<double> read_time_list(const YAML::Node &node, const ReadContext &ctx, const std::string &key);

// Markdown documentation of the estimate keys.
void print_estimate_keys(std::ostream &os);

}  // namespace rockcreep::coupling
