// Engineering structures on the FEM's viscoplastic-damage law: a circular opening (tunnel or borehole) in
// generalised plane strain under an anisotropic in-situ stress, excavated by stepping its support pressure
// down, then held for years; or any opening meshed in gmsh (a 2D section or a 3D model, its boundaries
// given roles) under the same loads (fem/STRUCTURES.md gives the model, its boundary conditions and checks).
//
// Sample use:
//   rockcreep::fem::StructureConfig config;           // a 1 m opening in a 20 m disc, Q2
//   config.in_situ = ...;                              // continuum signs: compression negative, Pa
//   config.protocol = {{StructureStageKind::Excavate, "excavate", 3600, 0},
//                      {StructureStageKind::Hold, "hold", 3.15e8, 0}};
//   rockcreep::fem::validate(config);                 // throws ConfigError naming the bad field
//   MyStructureObserver observer;                     // samples: wall convergence, damaged depth, ...
//   auto result = rockcreep::fem::run_opening(config, observer);
//   // Any other opening, from gmsh: its physical ids given roles, points on the excavation boundary.
//   config.file_mesh = {"tunnel.msh",
//                       {{1, BoundaryRole::Excavation}, {2, BoundaryRole::FarField}, {3,
//                       BoundaryRole::Roller}},
//                       {{"crown", 0.0, 2.5, 0.0}}};
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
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

// What a boundary of a mesh from a file does.
enum class BoundaryRole {
  Excavation,  // the opening's wall: traction (1 - x) sigma0 n - x p n, as the circular opening's
  FarField,    // traction sigma0 n
  Fixed,       // u = 0
  Roller       // u . n = 0 on a plane normal to x, y or z (the in-situ traction along the plane stays)
};
const char *to_string(BoundaryRole r);  // "excavation", "far_field", "fixed", "roller"

// A monitored point of a mesh from a file: it snaps to the nearest vertex of the excavation boundary.
struct MonitoredPoint {
  std::string name;
  double x = 0, y = 0, z = 0;  // m (z only in a 3D mesh)
};

// A mesh from a gmsh file instead of the log-polar opening (file empty: the log-polar opening). A 2D mesh
// (quadrilaterals in x, y) is the generalised-plane-strain section, a 3D one (hexahedra) a 3D model.
// The refinements and the degree are those of OpeningMesh.
struct FileMesh {
  std::string file;  // gmsh .msh (ASCII, format 1, 2 or 4); its physical ids are the boundary ids
  std::vector<std::pair<unsigned, BoundaryRole>> boundaries;  // every boundary id of the mesh, one role
  std::vector<MonitoredPoint> points;                         // on the excavation boundary
};

struct StructureConfig {
  Material material;
  OpeningMesh mesh;
  FileMesh file_mesh;  // file non-empty: the structure's mesh and boundaries come from it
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
  double excavated = 0;         // 0 before the excavation, 1 once the wall carries only the support
  double support_pressure = 0;  // Pa, compression positive
  // m, inward radial displacement of each wall point (config order); a mesh from a file: of each
  // monitored point along the excavation boundary's normal out of the rock (towards the opening).
  std::vector<double> convergence;
  // A mesh from a file: each monitored point's displacement (x, y, z), m.
  std::vector<std::array<double, 3>> displacement;
  double damaged_depth = 0;    // m from the wall: farthest point with D >= damage_threshold (0: none)
  double yielded_depth = 0;    // m from the wall: farthest point whose viscoplastic flow is active
  double damaged_measure = 0;  // m^2 of a section (per metre along the axis), m^3 in 3D: D >= threshold
  double yielded_measure = 0;  // m^2 or m^3 where the viscoplastic flow is active
  double max_damage = 0;       // anywhere
  double max_wall_damage = 0;  // in the ring of cells at the wall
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
  double spalling_time = -1;            // s from the start of the excavation: a wall point at critical damage
  double spalling_damaged_depth = 0;    // m, damaged depth then
  double spalling_damaged_measure = 0;  // m^2 or m^3, damaged area or volume then
  double failure_time = -1;             // s: no equilibrium found (the opening collapses)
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

// Checks every field; throws ConfigError (fem/run.h) naming the first bad one and its range. A mesh from a
// file is read and checked as well (check_mesh_file).
void validate(const StructureConfig &config);

// A bad mesh file or boundary roles: `key` is the configuration's field ("file_mesh.file",
// "file_mesh.boundaries.roller", "file_mesh.points.crown", ...), `message` what is wrong.
struct MeshError : std::runtime_error {
  MeshError(std::string key, std::string message);
  std::string key, message;
};

// What reading and checking a mesh file found.
struct MeshFileInfo {
  int dimension = 2;
  std::size_t cells = 0, vertices = 0;
  std::vector<unsigned> boundary_ids;  // those the mesh's faces carry
  double size = 0;                     // m, diagonal of the mesh's bounding box
  // Rigid-body modes: 2D with only tractions: the opening's point symmetry at the four far-field vertices
  // on the axes at this distance from the origin; else held by the fixed and roller boundaries.
  bool point_symmetric = false;
  double axis_radius = 0;
  bool pin_z = false;            // a 2D section without a fixed boundary: u_z = 0 at one vertex
  std::array<double, 3> pin{};   // that vertex
  std::vector<int> roller_axis;  // per config.file_mesh.boundaries entry: 0, 1, 2 (x, y, z), -1 not a roller
  struct Point {
    std::array<double, 3> at{}, normal{};  // the vertex, the unit normal out of the rock there
    double distance = 0;                   // m from the point as given
  };
  std::vector<Point> points;  // per config.file_mesh.points
};

// Reads config.file_mesh.file and checks it against the roles and points: every boundary id has one role,
// every named id is on the mesh, rollers lie on planes normal to an axis, the constraints hold every
// rigid-body mode, each point has an excavation-boundary vertex within 1% of the cells there. Throws
// MeshError.
MeshFileInfo check_mesh_file(const StructureConfig &config);

// Runs the protocol on the opening over MPI_COMM_WORLD (every rank calls it with the same configuration).
StructureResult run_opening(const StructureConfig &config, StructureObserver &observer);

}  // namespace rockcreep::fem
