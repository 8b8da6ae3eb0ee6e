// Cylinder problem, part 2: the global residual and tangent (step-44 style assembly). At every
// quadrature point the law advances from the accepted state to the current strain iterate and returns
// stress and consistent tangent; the trial state is kept until the step is accepted.
#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <cmath>

#include "fem/cylinder_problem.h"

namespace rockcreep::fem {

using namespace dealii;

AssemblyStats CylinderProblem::assemble_system(const Loads &loads, double dt,
                                               const AffineConstraints<double> &constraints) {
  system_matrix_ = 0;
  system_rhs_ = 0;
  AssemblyStats stats;

  FEValues<3> fe_values(mapping_, fe_, quadrature_, update_values | update_gradients | update_JxW_values);
  FEFaceValues<3> fe_face_values(mapping_, fe_, face_quadrature_,
                                 update_values | update_normal_vectors | update_JxW_values);
  const FEValuesExtractors::Vector displacement(0);
  const unsigned dofs_per_cell = fe_.n_dofs_per_cell(), n_q = quadrature_.size();
  FullMatrix<double> cell_matrix(dofs_per_cell, dofs_per_cell);
  Vector<double> cell_rhs(dofs_per_cell), cell_internal(dofs_per_cell);
  std::vector<types::global_dof_index> dof_indices(dofs_per_cell);
  std::vector<SymmetricTensor<2, 3>> strain(n_q), sym_grad(dofs_per_cell), sym_grad_C(dofs_per_cell);
  double force_scale_sq = 0;

  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    cell_matrix = 0;
    cell_rhs = 0;
    cell_internal = 0;
    fe_values[displacement].get_function_symmetric_gradients(trial_ghosted_, strain);
    const auto history = quadrature_point_history_.get_data(cell);

    for (unsigned q = 0; q < n_q; ++q) {
      const LawUpdate up = law_.update(history[q]->old_state, strain[q], dt);
      history[q]->new_state = up.state;
      history[q]->stress = up.stress;
      history[q]->equivalent_stress = up.equivalent_stress;
      stats.law_converged = stats.law_converged && up.converged;
      stats.failed = stats.failed || up.failed;
      stats.symmetric = stats.symmetric && up.symmetric;
      stats.max_inelastic_increment =
          std::max(stats.max_inelastic_increment, up.viscoplastic_increment + up.primary_increment);
      stats.max_damage_increment = std::max(stats.max_damage_increment, up.damage_increment);
      stats.max_viscoplastic_increment =
          std::max(stats.max_viscoplastic_increment, up.viscoplastic_increment);
      stats.max_damage = std::max(stats.max_damage, up.state.damage);

      const double JxW = fe_values.JxW(q);
      stats.integral_sigma_xx += up.stress[0][0] * JxW;
      stats.integral_damage += up.state.damage * JxW;
      stats.volume += JxW;

      for (unsigned i = 0; i < dofs_per_cell; ++i) {
        sym_grad[i] = fe_values[displacement].symmetric_gradient(i, q);
        sym_grad_C[i] = sym_grad[i] * up.tangent;
      }
      for (unsigned i = 0; i < dofs_per_cell; ++i) {
        cell_internal(i) += (sym_grad[i] * up.stress) * JxW;
        for (unsigned j = 0; j < dofs_per_cell; ++j) cell_matrix(i, j) += (sym_grad_C[i] * sym_grad[j]) * JxW;
      }
    }
    force_scale_sq += cell_internal.norm_sqr();
    cell_rhs -= cell_internal;

    // Dead loads: confining pressure on the hull, axial stress on end 2 (compression positive).
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      const auto id = cell->face(f)->boundary_id();
      double pressure = 0;
      if (id == 0)
        pressure = loads.sigma3;
      else if (id == 2 && !loads.strain_control)
        pressure = loads.sigma1;
      if (pressure == 0) continue;
      fe_face_values.reinit(cell, f);
      for (unsigned q = 0; q < face_quadrature_.size(); ++q) {
        const Tensor<1, 3> traction = -pressure * fe_face_values.normal_vector(q);
        for (unsigned i = 0; i < dofs_per_cell; ++i)
          cell_rhs(i) += traction * fe_face_values[displacement].value(i, q) * fe_face_values.JxW(q);
      }
    }

    cell->get_dof_indices(dof_indices);
    constraints.distribute_local_to_global(cell_matrix, cell_rhs, dof_indices, system_matrix_, system_rhs_);
  }
  system_matrix_.compress(VectorOperation::add);
  system_rhs_.compress(VectorOperation::add);

  // Global reductions of the statistics.
  stats.internal_force_scale = std::sqrt(Utilities::MPI::sum(force_scale_sq, comm_));
  stats.max_inelastic_increment = Utilities::MPI::max(stats.max_inelastic_increment, comm_);
  stats.max_damage_increment = Utilities::MPI::max(stats.max_damage_increment, comm_);
  stats.max_viscoplastic_increment = Utilities::MPI::max(stats.max_viscoplastic_increment, comm_);
  stats.max_damage = Utilities::MPI::max(stats.max_damage, comm_);
  stats.integral_sigma_xx = Utilities::MPI::sum(stats.integral_sigma_xx, comm_);
  stats.integral_damage = Utilities::MPI::sum(stats.integral_damage, comm_);
  stats.volume = Utilities::MPI::sum(stats.volume, comm_);
  stats.law_converged = Utilities::MPI::min(stats.law_converged ? 1 : 0, comm_) == 1;
  stats.failed = Utilities::MPI::max(stats.failed ? 1 : 0, comm_) == 1;
  stats.symmetric = Utilities::MPI::min(stats.symmetric ? 1 : 0, comm_) == 1;
  return stats;
}

// The trial state of every point becomes its accepted state.
void CylinderProblem::accept_step() {
  solution_ = trial_;
  solution_ghosted_ = solution_;
  for (const auto &cell : triangulation_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    for (auto &point : quadrature_point_history_.get_data(cell)) point->old_state = point->new_state;
  }
}

}  // namespace rockcreep::fem
