// A structure meshed in a file (fem/structure.h, config.file_mesh) against the log-polar opening:
//  - the opening's own grid written as a gmsh file and read back reproduces the opening (elastic under an
//    anisotropic in-situ stress with in-plane and antiplane shears, and a short Burgers creep);
//  - a quarter of it, rollers on its symmetry planes, agrees with the whole (elastic, and creep with
//    damage: convergence, damaged area, spalling time);
//  - bad meshes, roles and points are refused naming their field.
#include <gtest/gtest.h>

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_out.h>
#include <deal.II/grid/tria.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fem/run.h"
#include "fem/structure.h"
#include "fem_test_util.h"

namespace rockcreep::fem {
namespace {

namespace fs = std::filesystem;

struct Recorder : StructureObserver {
  std::vector<StructureSample> samples;
  void on_sample(const StructureSample &s) override { samples.push_back(s); }
};

// The tests' scratch folder (the mesh files they write), removed when the program ends.
struct ScratchFolder {
  fs::path dir = fs::temp_directory_path() / ("rockcreep_structure_mesh_" + std::to_string(::getpid()));
  ScratchFolder() { fs::create_directories(dir); }
  ~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};
fs::path scratch() {
  static const ScratchFolder folder;
  return folder.dir;
}

// The log-polar opening's grid as fem/opening_setup.cc builds it (rings r_i = a (R/a)^(i/n_r), spokes
// theta_j = 2 pi j / n_theta), whole or its quarter 0 <= theta <= pi/2, written by deal.II's GridOut:
// boundary ids 1 the wall, 2 the outer circle, 3 the plane y = 0, 4 the plane x = 0 (a quarter); a
// thickness > 0 extrudes it into a 3D mesh.
std::string write_log_polar(const std::string &name, double a, double R, unsigned n_theta, bool quarter,
                            double thickness = 0) {
  using namespace dealii;
  const double log_ratio = std::log(R / a);
  const unsigned n_r = std::max(1u, static_cast<unsigned>(std::lround(log_ratio * n_theta / (2 * M_PI))));
  const unsigned n_cells = quarter ? n_theta / 4 : n_theta, n_ring = quarter ? n_cells + 1 : n_cells;
  std::vector<Point<2>> vertices;
  for (unsigned i = 0; i <= n_r; ++i) {
    const double r = a * std::exp(log_ratio * i / n_r);
    for (unsigned j = 0; j < n_ring; ++j) {
      const double theta = 2 * M_PI * j / n_theta;
      vertices.emplace_back(r * std::cos(theta), r * std::sin(theta));
    }
  }
  std::vector<CellData<2>> cells;
  for (unsigned i = 0; i < n_r; ++i)
    for (unsigned j = 0; j < n_cells; ++j) {
      CellData<2> c;
      const unsigned j1 = (j + 1) % n_ring;
      c.vertices = {i * n_ring + j, (i + 1) * n_ring + j, i * n_ring + j1, (i + 1) * n_ring + j1};
      cells.push_back(c);
    }
  Triangulation<2> tria;
  tria.create_triangulation(vertices, cells, SubCellData());
  const double middle = std::sqrt(a * R), tol = 1e-9 * R;
  for (const auto &cell : tria.active_cell_iterators())
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      const Point<2> c = cell->face(f)->center();
      types::boundary_id id = c.norm() < middle ? 1 : 2;
      if (quarter && std::abs(c[1]) < tol) id = 3;
      if (quarter && std::abs(c[0]) < tol) id = 4;
      cell->face(f)->set_boundary_id(id);
    }
  const std::string file = (scratch() / name).string();
  std::ofstream out(file);
  out.precision(17);
  GridOut grid_out;
  grid_out.set_flags(GridOutFlags::Msh(true, true));
  if (thickness <= 0) {
    grid_out.write_msh(tria, out);
    return file;
  }
  // Extruded along z over `thickness` (two layers of cells): the lateral faces keep their ids, 5 is the
  // face z = 0 and 6 the face z = thickness.
  Triangulation<3> slab;
  GridGenerator::extrude_triangulation(tria, 3, thickness, slab);
  for (const auto &cell : slab.active_cell_iterators())
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      const Point<3> c = cell->face(f)->center();
      types::boundary_id id = std::hypot(c[0], c[1]) < middle ? 1 : 2;
      if (quarter && std::abs(c[1]) < tol) id = 3;
      if (quarter && std::abs(c[0]) < tol) id = 4;
      if (std::abs(c[2]) < tol) id = 5;
      if (std::abs(c[2] - thickness) < tol) id = 6;
      cell->face(f)->set_boundary_id(id);
    }
  grid_out.write_msh(slab, out);
  return file;
}

StructureConfig opening(int cells, int degree) {
  StructureConfig c;
  c.material = testing::elastic_material();
  c.mesh.radius = 1;
  c.mesh.outer_radius = 40;
  c.mesh.circumferential_cells = cells;
  c.mesh.degree = degree;
  c.in_situ = {-20e6, -10e6, -15e6, 3e6, 2e6, -1e6};
  c.protocol = {{StructureStageKind::Excavate, "excavate", 1.0, 0.0}};
  c.solver.initial_timestep = 1;
  c.solver.min_timestep = 1e-3;
  c.solver.min_steps_per_ramp = 1;
  return c;
}

// The same structure from a file: wall = excavation, outer circle = far field, springline and crown.
StructureConfig from_file(StructureConfig c, const std::string &file, bool quarter) {
  c.file_mesh.file = file;
  c.file_mesh.boundaries = {{1, BoundaryRole::Excavation}, {2, BoundaryRole::FarField}};
  if (quarter) {
    c.file_mesh.boundaries.push_back({3, BoundaryRole::Roller});
    c.file_mesh.boundaries.push_back({4, BoundaryRole::Roller});
  }
  c.file_mesh.points = {{"springline", 1.0, 0.0, 0.0}, {"crown", 0.0, 1.0, 0.0}};
  return c;
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

// The opening's grid at degree 1 without refinement is its vertices' polygon either way, so the file's
// copy is the same discrete problem: its wall convergence matches the opening's to solver accuracy.
TEST(StructureMesh, OpeningGridFromAFileReproducesTheOpening) {
  const StructureConfig c = opening(32, 1);
  const std::string file = write_log_polar("opening32.msh", 1, 40, 32, false);
  Recorder a, b;
  ASSERT_EQ(run_opening(c, a).status, RunStatus::Completed);
  const StructureConfig m = from_file(c, file, false);
  const MeshFileInfo info = check_mesh_file(m);
  EXPECT_EQ(info.dimension, 2);
  EXPECT_TRUE(info.point_symmetric);
  EXPECT_NEAR(info.axis_radius, 40, 1e-12);
  EXPECT_NEAR(info.points[1].normal[1], -1, 1e-12) << "the crown's normal out of the rock points down";
  ASSERT_EQ(run_opening(m, b).status, RunStatus::Completed);
  for (std::size_t k = 0; k < 2; ++k) {
    const double u = a.samples.back().convergence[k], v = b.samples.back().convergence[k];
    EXPECT_GT(u, 1e-4) << k;
    EXPECT_LT(rel(v, u), 1e-6) << k << ": " << u << " " << v;
    std::printf("[ measured ] point %zu: opening %.9g m, file %.9g m, relative difference %.2e\n", k, u, v,
                rel(v, u));
  }
  // The crown's displacement is its convergence along -y (plus the in-plane and antiplane parts).
  const auto &d = b.samples.back().displacement.at(1);
  EXPECT_NEAR(-d[1], b.samples.back().convergence[1], 1e-12);
  EXPECT_GT(std::abs(d[2]), 0) << "the antiplane shear moves the wall along the axis";
}

// Burgers creep (Maxwell + Kelvin in shear) for a day after the excavation: the file's copy follows the
// opening step by step.
TEST(StructureMesh, OpeningGridFromAFileCreepsAsTheOpening) {
  StructureConfig c = opening(16, 1);
  Material &m = c.material;
  m.stress_law = CreepStressLaw::Power;
  m.creep_exponent = 1;
  m.creep_threshold = 0;
  m.pressure_sensitivity = 0;
  m.dilatancy = 0;
  m.reference_ucs = 50e6;
  m.creep_rate = m.reference_ucs / (3 * 1e16);
  m.primary_modulus = 30e9;
  m.primary_viscosity = 30e9 * 3600;
  m.damage_enabled = false;
  c.in_situ = {-20e6, -12e6, -15e6, 2e6, 0, 0};
  c.protocol = {{StructureStageKind::Excavate, "excavate", 1.0, 0.0},
                {StructureStageKind::Hold, "hold", 86400.0, 0.0}};
  c.solver.initial_timestep = 0.5;
  c.solver.max_timestep = 86400;
  c.solver.max_inelastic_increment = 1e-4;
  c.solver.min_steps_per_ramp = 2;
  const std::string file = write_log_polar("opening16.msh", 1, 40, 16, false);
  Recorder a, b;
  ASSERT_EQ(run_opening(c, a).status, RunStatus::Completed);
  ASSERT_EQ(run_opening(from_file(c, file, false), b).status, RunStatus::Completed);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  const double elastic = a.samples[2].convergence[0];
  EXPECT_GT(a.samples.back().convergence[0], 1.2 * elastic) << "the wall creeps";
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    EXPECT_NEAR(a.samples[i].time, b.samples[i].time, 1e-9 * (1 + a.samples[i].time));
    for (std::size_t k = 0; k < 2; ++k)
      EXPECT_NEAR(b.samples[i].convergence[k], a.samples[i].convergence[k],
                  1e-6 * a.samples.back().convergence[k])
          << "sample " << i << ", point " << k;
  }
  std::printf("[ measured ] %zu samples; after a day: opening %.9g m, file %.9g m (elastic %.6g m)\n",
              a.samples.size(), a.samples.back().convergence[0], b.samples.back().convergence[0], elastic);
}

// A quarter of the opening with rollers on its symmetry planes (x = 0, y = 0) and the whole (held by the
// point-symmetry constraints) are the same problem under a symmetric in-situ stress.
TEST(StructureMesh, QuarterWithRollersMatchesTheWhole) {
  StructureConfig c = opening(32, 2);
  c.in_situ = {-20e6, -10e6, -15e6, 0, 0, 0};
  const std::string whole = write_log_polar("whole32.msh", 1, 40, 32, false);
  const std::string quarter = write_log_polar("quarter32.msh", 1, 40, 32, true);
  Recorder a, b;
  ASSERT_EQ(run_opening(from_file(c, whole, false), a).status, RunStatus::Completed);
  const StructureConfig q = from_file(c, quarter, true);
  const MeshFileInfo info = check_mesh_file(q);
  EXPECT_FALSE(info.point_symmetric);
  EXPECT_TRUE(info.pin_z);
  EXPECT_NEAR(info.points[1].normal[0], 0, 1e-12) << "the crown's normal lies in the roller plane x = 0";
  ASSERT_EQ(run_opening(q, b).status, RunStatus::Completed);
  for (std::size_t k = 0; k < 2; ++k) {
    const double u = a.samples.back().convergence[k], v = b.samples.back().convergence[k];
    EXPECT_GT(u, 1e-4);
    EXPECT_LT(rel(v, u), 5e-3) << k << ": " << u << " " << v;
    EXPECT_LT(rel(v, u), 1e-5) << k << ": " << u << " " << v;
    std::printf("[ measured ] point %zu: whole %.9g m, quarter %.9g m, relative difference %.2e\n", k, u, v,
                rel(v, u));
  }
  // Anisotropic: the springline (squeezed by the larger, horizontal stress) converges more than the crown.
  EXPECT_GT(a.samples.back().convergence[0], 1.5 * a.samples.back().convergence[1]);
}

// Creep with damage under a hydrostatic 25 MPa (the wall's hoop stress drives damage): the quarter's
// damaged area is a quarter of the whole's, its spalling time the whole's.
TEST(StructureMesh, QuarterWithRollersDamagesAsTheWhole) {
  StructureConfig c = opening(16, 2);
  c.material = testing::fast_creep_material();
  c.material.reference_ucs = 47e6;
  c.material.creep_rate = 1e-12;
  c.material.creep_threshold = 0;
  c.material.damage_rate = 1e-4;
  c.mesh.outer_radius = 20;
  c.in_situ = {-25e6, -25e6, -25e6, 0, 0, 0};
  c.protocol = {{StructureStageKind::Excavate, "excavate", 1.0, 0.0},
                {StructureStageKind::Hold, "hold", 30 * 86400.0, 0.0}};
  c.stop_at_spalling = true;
  c.solver.initial_timestep = 0.1;
  c.solver.min_steps_per_ramp = 2;
  c.solver.max_timestep = 86400;
  const std::string whole = write_log_polar("whole16.msh", 1, 20, 16, false);
  const std::string quarter = write_log_polar("quarter16.msh", 1, 20, 16, true);
  Recorder a, b;
  const StructureResult ra = run_opening(from_file(c, whole, false), a);
  const StructureResult rb = run_opening(from_file(c, quarter, true), b);
  ASSERT_GT(ra.spalling_time, 1.0);
  EXPECT_LT(rel(rb.spalling_time, ra.spalling_time), 5e-3) << ra.spalling_time << " " << rb.spalling_time;
  EXPECT_GT(ra.spalling_damaged_measure, 0);
  EXPECT_LT(rel(4 * rb.spalling_damaged_measure, ra.spalling_damaged_measure), 5e-3);
  EXPECT_LT(rel(b.samples.back().convergence[0], a.samples.back().convergence[0]), 5e-3);
  std::printf(
      "[ measured ] spalling at %.6g s (whole) and %.6g s (quarter); damaged area %.6g and 4 x %.6g m2\n",
      ra.spalling_time, rb.spalling_time, ra.spalling_damaged_measure, rb.spalling_damaged_measure);
  EXPECT_GT(a.samples.back().max_wall_damage, c.material.critical_damage - 1e-12);
  EXPECT_GT(a.samples.back().yielded_measure, 0);
}

std::string message(const StructureConfig &c) {
  try {
    validate(c);
  } catch (const ConfigError &e) {
    return e.what();
  }
  return "accepted";
}

TEST(StructureMesh, BadMeshesRolesAndPointsNameTheirField) {
  const StructureConfig c = opening(32, 2);
  const std::string whole = write_log_polar("bad_whole.msh", 1, 40, 32, false);
  const std::string quarter = write_log_polar("bad_quarter.msh", 1, 40, 32, true);
  StructureConfig q = from_file(c, quarter, true);
  q.in_situ = {-20e6, -10e6, -15e6, 0, 0, 0};
  EXPECT_EQ(message(q), "accepted");
  auto expect = [](const StructureConfig &x, const std::vector<std::string> &parts) {
    const std::string m = message(x);
    for (const auto &p : parts) EXPECT_NE(m.find(p), std::string::npos) << "'" << p << "' not in: " << m;
  };
  StructureConfig bad = q;
  bad.file_mesh.file = (scratch() / "no_such.msh").string();
  expect(bad, {"file_mesh.file", "cannot be read"});
  {
    const std::string f = (scratch() / "garbage.msh").string();
    std::ofstream(f) << "hello\n";
    bad.file_mesh.file = f;
    expect(bad, {"file_mesh.file", "not a gmsh mesh"});
  }
  {
    const std::string f = (scratch() / "triangles.msh").string();
    std::ofstream(f)
        << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n$EndNodes\n"
           "$Elements\n4\n1 1 2 1 1 1 2\n2 1 2 1 1 2 3\n3 1 2 1 1 3 1\n4 2 2 5 1 1 2 3\n$EndElements\n";
    bad.file_mesh.file = f;
    expect(bad, {"file_mesh.file", "triangle", "quadrilaterals"});
  }
  bad = q;
  bad.file_mesh.boundaries.pop_back();  // id 4 (x = 0) without a role
  expect(bad, {"file_mesh.boundaries", "id 4", "no role"});
  bad = q;
  bad.file_mesh.boundaries.push_back({9, BoundaryRole::Fixed});
  expect(bad, {"file_mesh.boundaries.fixed", "id 9 is not on the mesh", "1, 2, 3, 4"});
  bad = q;
  bad.file_mesh.boundaries[1].second = BoundaryRole::Roller;  // the outer circle
  expect(bad, {"file_mesh.boundaries.roller", "id 2", "not along x, y or z"});
  bad = q;
  bad.file_mesh.boundaries[3].second = BoundaryRole::FarField;  // x = 0 free: the quarter slides along x
  expect(bad, {"file_mesh.boundaries", "rigid-body mode free", "translation along x"});
  bad = q;
  bad.file_mesh.boundaries[2].second = BoundaryRole::FarField;
  bad.file_mesh.boundaries[3].second = BoundaryRole::FarField;  // tractions only, not point-symmetric
  expect(bad, {"file_mesh.boundaries", "only tractions", "fixed or roller"});
  bad = q;
  bad.file_mesh.points.push_back({"shoulder", 0.7, 0.7, 0});  // 0.01 m from the 45-degree vertex
  expect(bad, {"file_mesh.points.shoulder", "from the nearest vertex of the excavation boundary", "1%"});
  bad = q;
  bad.file_mesh.points.push_back({"far", 40, 0, 0});  // on the far field, not the excavation
  expect(bad, {"file_mesh.points.far"});
  bad = q;
  bad.in_situ.xz = 1e6;  // antiplane shear on rollers alone
  expect(bad, {"file_mesh.boundaries", "antiplane"});
  bad = q;
  bad.file_mesh.boundaries = {{1, BoundaryRole::FarField},
                              {2, BoundaryRole::FarField},
                              {3, BoundaryRole::Roller},
                              {4, BoundaryRole::Roller}};
  expect(bad, {"file_mesh.boundaries.excavation", "no excavation"});
  bad = q;
  bad.file_mesh.boundaries.push_back({3, BoundaryRole::Fixed});
  expect(bad, {"id 3 has two roles"});
  // The whole opening with tractions only is held by the point symmetry.
  EXPECT_EQ(message(from_file(c, whole, false)), "accepted");
}

// A 3D mesh: the quarter extruded along z, rollers on both z faces (plane strain), is the 2D quarter's
// problem (its solution does not depend on z): the same convergence at the springline and the crown, in
// the middle of the slab and on a face.
TEST(StructureMesh, ThreeDimensionalSlabWithRollersMatchesTheSection) {
  StructureConfig c = opening(16, 1);
  c.in_situ = {-20e6, -10e6, -15e6, 0, 0, 0};
  const std::string section = write_log_polar("section16.msh", 1, 40, 16, true);
  const std::string slab = write_log_polar("slab16.msh", 1, 40, 16, true, 0.5);
  Recorder a, b;
  ASSERT_EQ(run_opening(from_file(c, section, true), a).status, RunStatus::Completed);
  StructureConfig s = from_file(c, slab, true);
  s.file_mesh.boundaries.push_back({5, BoundaryRole::Roller});
  s.file_mesh.boundaries.push_back({6, BoundaryRole::Roller});
  s.file_mesh.points = {
      {"springline", 1.0, 0.0, 0.25}, {"crown", 0.0, 1.0, 0.25}, {"crown_face", 0.0, 1.0, 0.5}};
  const MeshFileInfo info = check_mesh_file(s);
  EXPECT_EQ(info.dimension, 3);
  EXPECT_FALSE(info.pin_z);
  EXPECT_NEAR(info.points[2].normal[1], -1, 1e-12) << "projected into both roller planes through it";
  ASSERT_EQ(run_opening(s, b).status, RunStatus::Completed);
  const double springline = a.samples.back().convergence[0], crown = a.samples.back().convergence[1];
  EXPECT_GT(springline, 1e-4);
  EXPECT_LT(rel(b.samples.back().convergence[0], springline), 1e-6);
  EXPECT_LT(rel(b.samples.back().convergence[1], crown), 1e-6);
  EXPECT_LT(rel(b.samples.back().convergence[2], crown), 1e-6);
  std::printf("[ measured ] section: springline %.9g m, crown %.9g m; slab: %.9g, %.9g, %.9g m\n", springline,
              crown, b.samples.back().convergence[0], b.samples.back().convergence[1],
              b.samples.back().convergence[2]);
  // Without the z rollers the slab could slide along z: refused.
  s.file_mesh.boundaries.resize(4);
  s.file_mesh.boundaries.push_back({5, BoundaryRole::FarField});
  s.file_mesh.boundaries.push_back({6, BoundaryRole::FarField});
  EXPECT_NE(message(s).find("translation along z"), std::string::npos) << message(s);
}

}  // namespace
}  // namespace rockcreep::fem
