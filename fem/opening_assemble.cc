// Opening, part 2: residual and tangent (the law at every quadrature point, from the in-situ strain plus
// the displacement's), the Newton iteration of one time step, and accepting a step.
#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fem/cell_tangent.h"
#include "fem/opening_problem.h"

namespace rockcreep::fem {

using namespace dealii;

template <int dim>
OpeningStats OpeningProblem<dim>::assemble(const WallLoads &loads, double dt, bool with_matrix) {
  if (with_matrix) system_matrix_ = 0;
  system_rhs_ = 0;
  OpeningStats stats;
  const double a = config_.mesh.radius, threshold = config_.damage_threshold;
  const double critical = law_.material().critical_damage;

  FEValues<dim> fe_values(mapping_, fe_, quadrature_, update_gradients | update_JxW_values);
  FEFaceValues<dim> fe_face_values(mapping_, fe_, face_quadrature_,
                                   update_values | update_normal_vectors | update_JxW_values);
  const unsigned n = fe_.n_dofs_per_cell(), n_q = quadrature_.size();
  FullMatrix<double> cell_matrix(n, n);
  Vector<double> cell_rhs(n), cell_internal(n), local(n);
  std::vector<types::global_dof_index> dofs(n);
  std::vector<unsigned> component(n);
  for (unsigned i = 0; i < n; ++i) component[i] = fe_.system_to_component_index(i).first;
  detail::CellTangent<dim> cell_tangent(fe_);
  double force_scale_sq = 0;
  const Stress &s0 = in_situ_;

  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    cell->get_dof_values(trial_ghosted_, local);
    cell_internal = 0;
    cell_rhs = 0;
    const auto history = history_.get_data(cell);
    for (unsigned q = 0; q < n_q; ++q) {
      double G[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};  // du_c/dx_d (d/dz = 0 in a section)
      for (unsigned i = 0; i < n; ++i) {
        const Tensor<1, dim> g = fe_values.shape_grad(i, q);
        for (unsigned d = 0; d < dim; ++d) G[component[i]][d] += local[i] * g[d];
      }
      Strain strain = initial_strain_;
      for (unsigned r = 0; r < 3; ++r)
        for (unsigned s = r; s < 3; ++s) strain[r][s] += 0.5 * (G[r][s] + G[s][r]);

      OpeningPointData &point = *history[q];
      const LawUpdate up = law_.update(point.old_state, strain, dt, point.flow_rate * dt);
      point.new_state = up.state;
      point.stress = up.stress;
      point.tangent = up.tangent;
      point.symmetric = up.symmetric;
      point.equivalent_stress = up.equivalent_stress;
      point.viscoplastic_increment = up.viscoplastic_increment;
      stats.law_converged = stats.law_converged && up.converged;
      stats.symmetric = stats.symmetric && up.symmetric;
      if (point.old_state.damage < critical) {
        stats.max_inelastic_increment =
            std::max(stats.max_inelastic_increment, up.viscoplastic_increment + up.primary_increment);
        stats.max_damage_increment = std::max(stats.max_damage_increment, up.damage_increment);
      }
      const double D = up.state.damage;
      stats.max_damage = std::max(stats.max_damage, D);
      if (point.wall_cell) stats.max_wall_damage = std::max(stats.max_wall_damage, D);
      const double JxW = fe_values.JxW(q);
      if (D >= threshold && D > 0) {
        if (!from_file_) stats.damaged_depth = std::max(stats.damaged_depth, point.radius - a);
        stats.damaged_measure += JxW;
      }
      if (up.viscoplastic_increment > 0) {
        if (!from_file_) stats.yielded_depth = std::max(stats.yielded_depth, point.radius - a);
        stats.yielded_measure += JxW;
      }

      for (unsigned i = 0; i < n; ++i) {
        const Tensor<1, dim> g = fe_values.shape_grad(i, q);
        const unsigned c = component[i];
        double f = 0;
        for (unsigned d = 0; d < dim; ++d) f += up.stress[c][d] * g[d];
        cell_internal(i) += f * JxW;
      }
    }
    if (with_matrix) cell_tangent.compute(fe_values, history, cell_matrix);
    force_scale_sq += cell_internal.norm_sqr();
    cell_rhs -= cell_internal;

    // Tractions: the in-situ stress on the outer circle (the far field); on the wall (the excavation) the
    // in-situ part not yet excavated plus the support pressure on the excavated part. A roller keeps the
    // in-situ traction along its plane (its normal part is the constraint's). Slice faces and fixed
    // boundaries carry none.
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      const auto role = roles_.find(cell->face(f)->boundary_id());
      if (role == roles_.end() || role->second == BoundaryRole::Fixed) continue;
      const bool wall = role->second == BoundaryRole::Excavation;
      const double in_situ_part = wall ? 1 - loads.excavated : 1.0;
      const double pressure = wall ? loads.excavated * loads.pressure : 0.0;
      fe_face_values.reinit(cell, f);
      for (unsigned q = 0; q < face_quadrature_.size(); ++q) {
        const Tensor<1, dim> n2 = fe_face_values.normal_vector(q);
        double t[3];
        for (unsigned c = 0; c < 3; ++c) {
          t[c] = 0;
          for (unsigned d = 0; d < dim; ++d) t[c] += in_situ_part * s0[c][d] * n2[d];
        }
        t[0] -= pressure * n2[0];
        t[1] -= pressure * n2[1];
        if (dim == 3 && from_file_) t[2] -= pressure * n2[dim - 1];
        const double JxW = fe_face_values.JxW(q);
        for (unsigned i = 0; i < n; ++i) {
          const unsigned c = component[i];
          cell_rhs(i) += t[c] * fe_face_values.shape_value_component(i, q, c) * JxW;
        }
      }
    }
    cell->get_dof_indices(dofs);
    if (with_matrix)
      constraints_.distribute_local_to_global(cell_matrix, cell_rhs, dofs, system_matrix_, system_rhs_);
    else
      constraints_.distribute_local_to_global(cell_rhs, dofs, system_rhs_);
  }
  if (with_matrix) system_matrix_.compress(VectorOperation::add);
  system_rhs_.compress(VectorOperation::add);

  stats.internal_force_scale = std::sqrt(Utilities::MPI::sum(force_scale_sq, comm_));
  for (double *x : {&stats.max_inelastic_increment, &stats.max_damage_increment, &stats.max_damage,
                    &stats.max_wall_damage, &stats.damaged_depth, &stats.yielded_depth})
    *x = Utilities::MPI::max(*x, comm_);
  for (double *x : {&stats.damaged_measure, &stats.yielded_measure}) *x = Utilities::MPI::sum(*x, comm_);
  stats.law_converged = Utilities::MPI::min(stats.law_converged ? 1 : 0, comm_) == 1;
  stats.symmetric = Utilities::MPI::min(stats.symmetric ? 1 : 0, comm_) == 1;
  return stats;
}

// Newton from the accepted solution extrapolated along the last accepted increment (within a stage).
// The residual is measured against the internal force; each Krylov solve is asked for ten times the
// accuracy Newton still needs, and at least solver.linear_tolerance.
template <int dim>
bool OpeningProblem<dim>::solve_step(const WallLoads &loads, double dt, OpeningStats &stats) {
  trial_ = solution_;
  if (predictor_valid_ && dt > 0 && last_dt_ > 0) trial_.add(dt / last_dt_, last_increment_);
  double previous = std::numeric_limits<double>::infinity();
  const Solver &sv = config_.solver;
  for (int it = 0; it <= sv.max_newton_iterations; ++it) {
    trial_ghosted_ = trial_;
    {
      const ScopedTime time(work_.assembly_time);
      stats = assemble(loads, dt, true);
    }
    ++work_.newton_iterations;
    if (!stats.law_converged) return failure_reason_ = "local return map", false;
    const double residual = system_rhs_.l2_norm();
    const double target = sv.newton_tolerance * stats.internal_force_scale;
    if (!std::isfinite(residual)) return failure_reason_ = "non-finite residual", false;
    if (residual <= target) return true;
    if (it > 3 && residual > 10 * previous) return failure_reason_ = "diverging", false;
    previous = residual;
    if (it == sv.max_newton_iterations) break;
    if (!krylov_.ready()) setup_linear_solver();
    unsigned iterations = 0;
    newton_update_ = 0;
    const double tolerance = std::clamp(0.1 * target / residual, 1e-12, sv.linear_tolerance);
    if (!krylov_.solve(system_matrix_, system_rhs_, newton_update_, stats.symmetric, tolerance, work_,
                       iterations))
      return failure_reason_ = "linear solver", false;
    constraints_.distribute(newton_update_);
    trial_ += newton_update_;
  }
  failure_reason_ = "too many iterations";
  return false;
}

template <int dim>
void OpeningProblem<dim>::accept_step(double dt) {
  last_increment_ = trial_;
  last_increment_ -= solution_;
  last_dt_ = dt;
  predictor_valid_ = dt > 0;
  solution_ = trial_;
  solution_ghosted_ = solution_;
  for (const auto &cell : triangulation_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    for (auto &point : history_.get_data(cell)) {
      point->old_state = point->new_state;
      if (dt > 0) point->flow_rate = point->viscoplastic_increment / dt;
    }
  }
}

template class OpeningProblem<2>;
template class OpeningProblem<3>;

}  // namespace rockcreep::fem
