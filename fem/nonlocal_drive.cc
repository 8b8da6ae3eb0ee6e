// Implicit-gradient smoothing of the damage drive (fem/nonlocal_drive.h, fem/LAW.md §2a).
#include "fem/nonlocal_drive.h"

#include <deal.II/base/index_set.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/petsc_solver.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/sparsity_tools.h>
#include <deal.II/lac/vector.h>

#include <stdexcept>

namespace rockcreep::fem {

using namespace dealii;

NonlocalDrive::NonlocalDrive(const parallel::distributed::Triangulation<3> &triangulation,
                             const Mapping<3> &mapping, unsigned degree, const Quadrature<3> &quadrature,
                             double length, MPI_Comm communicator)
    : mapping_(mapping),
      fe_(degree),
      dof_handler_(triangulation),
      quadrature_(quadrature),
      comm_(communicator) {
  dof_handler_.distribute_dofs(fe_);
  const IndexSet owned = dof_handler_.locally_owned_dofs();
  IndexSet relevant;
  DoFTools::extract_locally_relevant_dofs(dof_handler_, relevant);
  DynamicSparsityPattern dsp(relevant);
  DoFTools::make_sparsity_pattern(dof_handler_, dsp);
  SparsityTools::distribute_sparsity_pattern(dsp, owned, comm_, relevant);
  matrix_.reinit(owned, owned, dsp, comm_);
  rhs_.reinit(owned, comm_);
  field_.reinit(owned, comm_);
  field_ghosted_.reinit(owned, relevant, comm_);

  // M + l^2 K, once for the run (the mesh does not change).
  FEValues<3> fe_values(mapping_, fe_, quadrature_, update_values | update_gradients | update_JxW_values);
  const unsigned n = fe_.n_dofs_per_cell();
  FullMatrix<double> cell_matrix(n, n);
  std::vector<types::global_dof_index> dofs(n);
  const double l2 = length * length;
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    cell_matrix = 0;
    for (unsigned q = 0; q < quadrature_.size(); ++q)
      for (unsigned i = 0; i < n; ++i)
        for (unsigned j = 0; j < n; ++j)
          cell_matrix(i, j) += (fe_values.shape_value(i, q) * fe_values.shape_value(j, q) +
                                l2 * fe_values.shape_grad(i, q) * fe_values.shape_grad(j, q)) *
                               fe_values.JxW(q);
    cell->get_dof_indices(dofs);
    matrix_.add(dofs, cell_matrix);
  }
  matrix_.compress(VectorOperation::add);
  // The mass term makes the matrix well conditioned for any l of the order of the cell size or larger
  // (its condition number grows like 1 + (l/h)^2), so point Jacobi is enough.
  preconditioner_.initialize(matrix_);
}

std::vector<double> NonlocalDrive::smooth(const std::vector<double> &values) {
  const unsigned n = fe_.n_dofs_per_cell(), n_q = quadrature_.size();
  FEValues<3> fe_values(mapping_, fe_, quadrature_, update_values | update_JxW_values);
  Vector<double> cell_rhs(n);
  std::vector<types::global_dof_index> dofs(n);
  rhs_ = 0;
  std::size_t k = 0;
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    if (k + n_q > values.size()) throw std::logic_error("NonlocalDrive::smooth: too few values");
    fe_values.reinit(cell);
    cell_rhs = 0;
    for (unsigned q = 0; q < n_q; ++q, ++k)
      for (unsigned i = 0; i < n; ++i)
        cell_rhs(i) += fe_values.shape_value(i, q) * values[k] * fe_values.JxW(q);
    cell->get_dof_indices(dofs);
    rhs_.add(dofs, cell_rhs);
  }
  if (k != values.size()) throw std::logic_error("NonlocalDrive::smooth: too many values");
  rhs_.compress(VectorOperation::add);

  // Started from the last field (it changes little between accepted steps).
  const double rhs_norm = rhs_.l2_norm();
  iterations_ = 0;
  if (rhs_norm > 0) {
    SolverControl control(1000, 1e-12 * rhs_norm);
    PETScWrappers::SolverCG cg(control, comm_);
    cg.solve(matrix_, field_, rhs_, preconditioner_);
    iterations_ = control.last_step();
  } else {
    field_ = 0;
  }
  field_ghosted_ = field_;

  std::vector<double> smoothed(values.size());
  std::vector<double> at_points(n_q);
  k = 0;
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    fe_values.get_function_values(field_ghosted_, at_points);
    for (unsigned q = 0; q < n_q; ++q, ++k) smoothed[k] = at_points[q];
  }
  return smoothed;
}

}  // namespace rockcreep::fem
