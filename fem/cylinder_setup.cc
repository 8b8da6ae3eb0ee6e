// Cylinder problem, part 1: mesh, degrees of freedom, quadrature-point history, boundary constraints.
#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparsity_tools.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "fem/cylinder_problem.h"

namespace rockcreep::fem {

using namespace dealii;

CylinderProblem::CylinderProblem(const Config &config, Observer &observer, MPI_Comm communicator)
    : config_(config),
      observer_(observer),
      comm_(communicator),
      pcout_(std::cout, false),
      law_(config.material, config.solver.time_integration),
      triangulation_(communicator),
      fe_(FE_Q<3>(config.mesh.degree), 3),
      mapping_(config.mesh.degree),
      dof_handler_(triangulation_),
      quadrature_(config.mesh.degree + 1),
      face_quadrature_(config.mesh.degree + 1),
      krylov_(communicator) {}

// 50 x 100 mm by default; the hull keeps its CylindricalManifold through refinement. A square section is
// a box of axial_subdivisions x n x n cells, the ends boundary ids 1 and 2, its sides 0.
void CylinderProblem::make_grid() {
  const Mesh &mesh = config_.mesh;
  const double radius = mesh.diameter / 2, half_length = mesh.height / 2;
  if (mesh.shape == SectionShape::Round) {
    GridGenerator::subdivided_cylinder(triangulation_, mesh.axial_subdivisions, radius, half_length);
  } else {
    const int n = mesh.lateral_subdivisions > 0
                      ? mesh.lateral_subdivisions
                      : std::max(2, 2 * static_cast<int>(std::lround(mesh.axial_subdivisions * mesh.diameter /
                                                                     mesh.height / 2)));
    GridGenerator::subdivided_hyper_rectangle(
        triangulation_,
        {static_cast<unsigned>(mesh.axial_subdivisions), static_cast<unsigned>(n), static_cast<unsigned>(n)},
        Point<3>(-half_length, -radius, -radius), Point<3>(half_length, radius, radius));
    const double tol = 1e-9 * mesh.height;
    for (const auto &cell : triangulation_.active_cell_iterators())
      for (const auto f : cell->face_indices()) {
        if (!cell->face(f)->at_boundary()) continue;
        const double x = cell->face(f)->center()[0];
        cell->face(f)->set_boundary_id(x < -half_length + tol ? 1 : x > half_length - tol ? 2 : 0);
      }
  }
  triangulation_.refine_global(mesh.refinements);
}

void CylinderProblem::setup_system() {
  dof_handler_.distribute_dofs(fe_);
  locally_owned_ = dof_handler_.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(dof_handler_, locally_relevant_);

  const FEValuesExtractors::Scalar ux(0), uy(1), uz(2);
  end1_axial_ = DoFTools::extract_boundary_dofs(dof_handler_, fe_.component_mask(ux), {1});
  end2_axial_ = DoFTools::extract_boundary_dofs(dof_handler_, fe_.component_mask(ux), {2});
  ComponentMask radial(3, true);
  radial.set(0, false);
  end_radial_ = DoFTools::extract_boundary_dofs(dof_handler_, radial, {1, 2});
  if (!config_.mesh.bonded_ends) find_pins();
  setup_platens();

  // The pattern holds every coupling, so it serves all constraint sets (stress or strain control); with
  // rigid platens also those of the master dof, which the tied end-2 dofs pass on to it.
  IndexSet rows = locally_relevant_;
  if (config_.mesh.rigid_platens) rows.add_index(platen_master_);
  DynamicSparsityPattern dsp(rows);
  if (config_.mesh.rigid_platens) {
    Loads stress_control;
    DoFTools::make_sparsity_pattern(dof_handler_, dsp, make_constraints(stress_control, true), true);
  } else {
    DoFTools::make_sparsity_pattern(dof_handler_, dsp);
  }
  SparsityTools::distribute_sparsity_pattern(dsp, locally_owned_, comm_, rows);
  system_matrix_.reinit(locally_owned_, locally_owned_, dsp, comm_);

  system_rhs_.reinit(locally_owned_, comm_);
  newton_update_.reinit(locally_owned_, comm_);
  solution_.reinit(locally_owned_, comm_);
  trial_.reinit(locally_owned_, comm_);
  trial_ghosted_.reinit(locally_owned_, locally_relevant_, comm_);
  solution_ghosted_.reinit(locally_owned_, locally_relevant_, comm_);
  last_increment_.reinit(locally_owned_, comm_);
  previous_increment_.reinit(locally_owned_, comm_);

  const double length = config_.material.nonlocal_length;
  if (length > 0 && config_.material.damage_enabled) {
    nonlocal_ = std::make_unique<NonlocalDrive>(triangulation_, mapping_, config_.mesh.degree, quadrature_,
                                                length, comm_);
    const double h = Utilities::MPI::max(GridTools::maximal_cell_diameter(triangulation_, mapping_), comm_);
    std::ostringstream line;
    line << std::setprecision(3) << "fem: nonlocal damage drive over " << 1e3 * length
         << " mm; largest cell diameter " << 1e3 * h << " mm"
         << (h > 2 * length ? " (too coarse to resolve it: refine the mesh)" : "");
    observer_.on_message(line.str());
  } else if (config_.mesh.bonded_ends && config_.material.damage_enabled) {
    observer_.on_message(
        "fem: bonded ends with a local damage drive: the time to failure depends on the "
        "mesh (set material.fem.nonlocal_length, fem/LAW.md §2a)");
  }
}

// Rigid-body pins for frictionless ends: at end 1 (already u_x = 0), the axis vertex gets u_y = u_z = 0
// and the rim vertex at (y, z) = (R, 0) gets u_z = 0. Both vanish in the homogeneous solution, so the pins
// add no stress. Every rank that sees the vertex adds the same constraint.
void CylinderProblem::find_pins() {
  const double radius = config_.mesh.diameter / 2, tol = 1e-8 * radius;
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (cell->is_artificial()) continue;
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary() || cell->face(f)->boundary_id() != 1) continue;
      const auto face = cell->face(f);
      for (const auto v : face->vertex_indices()) {
        const Point<3> &p = face->vertex(v);
        if (std::hypot(p[1], p[2]) < tol) {
          pins_.push_back(face->vertex_dof_index(v, 1));
          pins_.push_back(face->vertex_dof_index(v, 2));
        } else if (std::abs(p[1] - radius) < tol && std::abs(p[2]) < tol) {
          pins_.push_back(face->vertex_dof_index(v, 2));
        }
      }
    }
  }
  std::sort(pins_.begin(), pins_.end());
  pins_.erase(std::unique(pins_.begin(), pins_.end()), pins_.end());
  const unsigned found = Utilities::MPI::max(static_cast<unsigned>(pins_.size()), comm_);
  AssertThrow(found >= 1, ExcMessage("fem: no axis vertex on end 1 for the rigid-body pins"));
}

// Rigid platens: the master dof of end 2 and the end's area. Frictional ends: a PlatenPoint per face
// quadrature point of every end face.
void CylinderProblem::setup_platens() {
  if (config_.mesh.rigid_platens) {
    types::global_dof_index lowest = numbers::invalid_dof_index;
    for (const auto dof : end2_axial_) lowest = std::min(lowest, dof);
    platen_master_ = Utilities::MPI::min(lowest, comm_);
    FEFaceValues<3> fv(mapping_, fe_, face_quadrature_, update_JxW_values);
    double area = 0;
    for (const auto &cell : dof_handler_.active_cell_iterators()) {
      if (!cell->is_locally_owned()) continue;
      for (const auto f : cell->face_indices())
        if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == 2) {
          fv.reinit(cell, f);
          for (unsigned q = 0; q < face_quadrature_.size(); ++q) area += fv.JxW(q);
        }
    }
    end2_area_ = Utilities::MPI::sum(area, comm_);
  }
  if (!frictional_ends()) return;
  platen_offset_.assign(triangulation_.n_active_cells(), -1);
  for (const auto &cell : triangulation_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary() || cell->face(f)->boundary_id() == 0) continue;
      if (platen_offset_[cell->active_cell_index()] < 0)
        platen_offset_[cell->active_cell_index()] = static_cast<long>(platen_points_.size());
      platen_points_.resize(platen_points_.size() + face_quadrature_.size());
    }
  }
}

// Each point's distance from the lateral surface (radial for a round section, to the nearest side for a
// square one) and whether its cell touches that surface.
void CylinderProblem::setup_quadrature_point_history() {
  const double half_width = config_.mesh.diameter / 2;
  const bool round = config_.mesh.shape == SectionShape::Round;
  FEValues<3> fv(mapping_, fe_, quadrature_, update_quadrature_points);
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    quadrature_point_history_.initialize(cell, quadrature_.size());
    bool surface = false;
    for (const auto f : cell->face_indices())
      surface = surface || (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == 0);
    fv.reinit(cell);
    const auto history = quadrature_point_history_.get_data(cell);
    for (unsigned q = 0; q < quadrature_.size(); ++q) {
      const Point<3> &p = fv.quadrature_point(q);
      history[q]->wall_distance = std::max(
          0.0, half_width - (round ? std::hypot(p[1], p[2]) : std::max(std::abs(p[1]), std::abs(p[2]))));
      history[q]->surface_cell = surface;
    }
  }
}

// Constraints of one Newton iteration. The first iteration of a step carries what the prescribed values
// still lack at the first iterate trial_ghosted_ (inhomogeneous); the later ones are homogeneous.
AffineConstraints<double> CylinderProblem::make_constraints(const Loads &loads, bool homogeneous) const {
  AffineConstraints<double> c(locally_relevant_);
  auto fix = [&](types::global_dof_index dof, double value) {
    if (c.is_constrained(dof)) return;
    c.add_line(dof);
    if (!homogeneous) c.set_inhomogeneity(dof, value - trial_ghosted_(dof));
  };
  for (const auto dof : end1_axial_) fix(dof, 0);
  if (loads.strain_control)
    for (const auto dof : end2_axial_) fix(dof, loads.platen_displacement);
  if (tied_platen(loads))
    for (const auto dof : end2_axial_) {
      if (dof == platen_master_ || c.is_constrained(dof)) continue;
      c.add_line(dof);
      c.add_entry(dof, platen_master_, 1.0);  // every accepted state and predictor already has u = u_master
    }
  if (config_.mesh.bonded_ends)
    for (const auto dof : end_radial_) fix(dof, 0);
  for (const auto dof : pins_) fix(dof, 0);
  c.close();
  return c;
}

}  // namespace rockcreep::fem
