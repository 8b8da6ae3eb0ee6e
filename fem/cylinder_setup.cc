// Cylinder problem, part 1: mesh, degrees of freedom, quadrature-point history, boundary constraints.
#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparsity_tools.h>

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
      law_(config.material),
      triangulation_(communicator),
      fe_(FE_Q<3>(config.mesh.degree), 3),
      mapping_(config.mesh.degree),
      dof_handler_(triangulation_),
      quadrature_(config.mesh.degree + 1),
      face_quadrature_(config.mesh.degree + 1),
      krylov_(communicator) {}

// 50 x 100 mm by default; the hull keeps its CylindricalManifold through refinement.
void CylinderProblem::make_grid() {
  const double radius = config_.mesh.diameter / 2, half_length = config_.mesh.height / 2;
  GridGenerator::subdivided_cylinder(triangulation_, config_.mesh.axial_subdivisions, radius, half_length);
  triangulation_.refine_global(config_.mesh.refinements);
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

  // The pattern holds every coupling, so it serves all constraint sets (stress or strain control).
  DynamicSparsityPattern dsp(locally_relevant_);
  DoFTools::make_sparsity_pattern(dof_handler_, dsp);
  SparsityTools::distribute_sparsity_pattern(dsp, locally_owned_, comm_, locally_relevant_);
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

void CylinderProblem::setup_quadrature_point_history() {
  for (const auto &cell : triangulation_.active_cell_iterators())
    if (cell->is_locally_owned()) quadrature_point_history_.initialize(cell, quadrature_.size());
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
  if (config_.mesh.bonded_ends)
    for (const auto dof : end_radial_) fix(dof, 0);
  for (const auto dof : pins_) fix(dof, 0);
  c.close();
  return c;
}

}  // namespace rockcreep::fem
