// Engineering structures on the FEM's viscoplastic-damage law: a circular opening (tunnel or borehole) in
// generalised plane strain under an anisotropic in-situ stress, excavated by stepping its support pressure
// down, then held for years (fem/STRUCTURES.md gives the model, its boundary conditions and checks).
//
// Sample use:
//   rockcreep::fem::StructureConfig config;           // a 1 m opening in a 20 m disc, Q2
//   config.in_situ = ...;                              // continuum signs: compression negative, Pa
//   config.protocol = {{StructureStageKind::Excavate, "excavate", 3600, 0},
//                      {StructureStageKind::Hold, "hold", 3.15e8, 0}};
//   rockcreep::fem::validate(config);                 // throws ConfigError naming the bad field
//   MyStructureObserver observer;                     // samples: wall convergence, damaged depth, ...
//   auto result = rockcreep::fem::run_opening(config, observer);
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fem/config.h"
#include "fem/records.h"

namespace rockcreep::fem {

// The section: x across it, y the second in-plane direction (up for a horizontal tunnel), z along the
// opening's axis. The mesh is log-polar (cells about square, growing with the radius) and periodic in the
// angle: `circumferential_cells` around before refinement, as many rings as make the cells square.
struct OpeningMesh {
  double radius = 1.0;             // m, radius a of the opening
  double outer_radius = 20.0;      // m, radius of the modelled disc (at least 10 a)
  int circumferential_cells = 32;  // cells around the opening before refinement (a multiple of 4)
  int refinements = 0;             // global refinements
  int degree = 2;                  // Q1 or Q2 displacement
  // > 0: a 3D slice of this thickness along the axis (u_z = 0 on both faces, plane strain), slice_cells
  // cells across it before refinement; 0: the 2D section.
  double slice_thickness = 0;  // m
  int slice_cells = 1;
};

enum class StructureStageKind {
  Excavate,  // the wall's traction goes from the in-situ one to the support pressure over `duration`
  Hold,      // keep the support pressure for `duration`
  Support    // ramp the support pressure to `support_pressure` over `duration` (after the excavation)
};
const char *to_string(StructureStageKind k);  // "excavate", "hold", "support"

struct StructureStage {
  StructureStageKind kind = StructureStageKind::Hold;
  std::string name;
  double duration = 3600;       // s
  double support_pressure = 0;  // Pa, compression positive: at the end of an Excavate or Support stage
};

// A symmetric stress in the section's axes, Pa.
struct StressTensor {
  double xx = 0, yy = 0, zz = 0, xy = 0, xz = 0, yz = 0;
};

// A point on the wall whose radial convergence is reported (its angle from x must fall on a mesh vertex:
// a multiple of 360 / circumferential_cells degrees).
struct WallPoint {
  std::string name;
  double angle = 0;  // rad, counter-clockwise from x
};

struct StructureConfig {
  Material material;
  OpeningMesh mesh;
  // Pre-excavation stress in the section's axes, continuum signs (tension positive), Pa. Uniform; the
  // rock holds it at rest before the excavation (its Kelvin strain in equilibrium with it).
  StressTensor in_situ;
  Solver solver;
  std::vector<StructureStage> protocol;
  std::vector<WallPoint> wall_points = {{"springline", 0.0}, {"crown", 1.5707963267948966}};
  double damage_threshold = 0.3;  // D above which a point counts in the damaged zone
  std::vector<double>
      field_times;                // s from the start of the excavation: fields written then (and at the end)
  bool stop_at_spalling = false;  // end the run at the spalling onset (status Failed)
};

struct StructureSample {
  std::int64_t step = 0;
  double time = 0;  // s from the start of the excavation
  int stage = 0;
  double excavated = 0;             // 0 before the excavation, 1 once the wall carries only the support
  double support_pressure = 0;      // Pa, compression positive
  std::vector<double> convergence;  // m, inward radial displacement of each wall point (config order)
  double damaged_depth = 0;         // m from the wall: farthest point with D >= damage_threshold (0: none)
  double yielded_depth = 0;         // m from the wall: farthest point whose viscoplastic flow is active
  double max_damage = 0;            // anywhere
  double max_wall_damage = 0;       // in the ring of cells at the wall
};

// One quadrature point of a stress profile (rock-mechanics signs: compression positive), in polar axes.
struct ProfilePoint {
  int ray = 0;        // index into wall_points: the point lies next to that wall point's radial line
  double radius = 0;  // m from the axis
  double angle = 0;   // rad
  double sigma_rr = 0, sigma_tt = 0, sigma_zz = 0, sigma_rt = 0, sigma_rz = 0, sigma_tz = 0;  // Pa
  double damage = 0;
  double equivalent_stress = 0;  // Pa, the law's s of the effective stress
};

struct StructureResult {
  // Failed: no equilibrium even at solver.min_timestep, or the spalling onset with stop_at_spalling.
  RunStatus status = RunStatus::Completed;
  double spalling_time = -1;          // s from the start of the excavation: a wall point at critical damage
  double spalling_damaged_depth = 0;  // m, damaged depth then
  double failure_time = -1;           // s: no equilibrium found (the opening collapses)
  StructureSample final_sample;
  std::int64_t dofs = 0, steps = 0, newton_iterations = 0, linear_iterations = 0;
  double wall_time = 0;  // s
};

class StructureObserver {
 public:
  virtual ~StructureObserver() = default;
  virtual void on_sample(const StructureSample &) {}
  virtual void on_message(const std::string &) {}
  // At the end of every stage (rank 0 receives every rank's points; others an empty list): the quadrature
  // points next to each wall point's radial line, sorted by ray and radius.
  virtual void on_profile(int /*stage*/, double /*time*/, const std::vector<ProfilePoint> &) {}
  // Directory and file stem for the fields (.pvtu per output time, a .pvd series); empty: no fields.
  virtual std::string field_output_stem() { return {}; }
  virtual bool stop_requested() { return false; }
};

// Checks every field; throws ConfigError (fem/run.h) naming the first bad one and its range.
void validate(const StructureConfig &config);

// Runs the protocol on the opening over MPI_COMM_WORLD (every rank calls it with the same configuration).
StructureResult run_opening(const StructureConfig &config, StructureObserver &observer);

}  // namespace rockcreep::fem
