// Cylinder problem, part 3: Krylov solve of the linearised system and the global Newton iteration.
#include <deal.II/base/mpi.h>
#include <deal.II/base/timer.h>
#include <deal.II/dofs/dof_tools.h>

#include <petscksp.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "fem/cylinder_problem.h"

namespace rockcreep::fem {

using namespace dealii;

// The Krylov solver: CG where the tangent is symmetric, GMRES(200) otherwise, preconditioned by
// smoothed-aggregation AMG (PETSc GAMG) built on the rigid-body modes of the mesh. Each solve stops when
// the true (unpreconditioned) residual has dropped by `tolerance` from its start (solve_step chooses it);
// Newton's own residual test decides the accuracy. PETSC_OPTIONS in the environment overrides the
// choices at every solve (e.g. PETSC_OPTIONS="-pc_type hypre" for BoomerAMG). On the 33,363-DoF CalculiX
// problem the run took 323 s with scalar BoomerAMG (HMIS, ext+i; three quarters of the time in its
// smoother), 63 s with this GAMG, and 9 s with the Newton changes of solve_step on top.
void CylinderProblem::setup_linear_solver() {
  Mat A = system_matrix_;
  // Node-interleaved numbering (x, y, z of a support point consecutive) lets the AMG treat the three
  // components of a node as one block; deal.II numbers an FESystem's dofs so, but check before relying.
  std::map<types::global_dof_index, Point<3>> points;
  DoFTools::map_dofs_to_support_points(mapping_, dof_handler_, points);
  std::vector<int> component(locally_owned_.n_elements(), -1);
  std::vector<types::global_dof_index> dof_indices(fe_.n_dofs_per_cell());
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    cell->get_dof_indices(dof_indices);
    for (unsigned i = 0; i < dof_indices.size(); ++i)
      if (locally_owned_.is_element(dof_indices[i]))
        component[locally_owned_.index_within_set(dof_indices[i])] =
            static_cast<int>(fe_.system_to_component_index(i).first);
  }
  bool interleaved = locally_owned_.is_contiguous() && component.size() % 3 == 0;
  const types::global_dof_index first = interleaved ? *locally_owned_.begin() : 0;
  for (std::size_t k = 0; interleaved && k < component.size(); ++k)
    interleaved = component[k] == static_cast<int>(k % 3) &&
                  points.at(first + k).distance(points.at(first + k - k % 3)) == 0;
  interleaved = Utilities::MPI::min(interleaved ? 1 : 0, comm_) == 1;

  MatNullSpace rigid = nullptr;
  if (interleaved) {
    Vec coordinates;
    VecCreateMPI(comm_, static_cast<PetscInt>(component.size()), PETSC_DETERMINE, &coordinates);
    VecSetBlockSize(coordinates, 3);
    PetscScalar *c;
    VecGetArray(coordinates, &c);
    for (std::size_t k = 0; k < component.size(); ++k) c[k] = points.at(first + k)[component[k]];
    VecRestoreArray(coordinates, &c);
    MatNullSpaceCreateRigidBody(coordinates, &rigid);
    VecDestroy(&coordinates);
  } else {
    observer_.on_message("fem: dofs not node-interleaved: AMG without rigid-body modes");
  }
  krylov_.create(A, rigid, 3);
  if (rigid) MatNullSpaceDestroy(&rigid);
}

// The matrix is always the current tangent (fem/krylov.h keeps or rebuilds the AMG hierarchy).
bool CylinderProblem::solve_linear(bool symmetric, double tolerance, unsigned &iterations) {
  newton_update_ = 0;
  iterations = 0;
  if (system_rhs_.l2_norm() == 0) return true;
  if (!krylov_.ready()) setup_linear_solver();
  return krylov_.solve(system_matrix_, system_rhs_, newton_update_, symmetric, tolerance, work_, iterations);
}

// One time step: Newton to equilibrium at `loads` over `dt`, from the accepted solution extrapolated along
// the last accepted steps (within a stage; a creep or ramp step then starts close to its answer).
// The first iterate gets what the prescribed displacements still lack (inhomogeneous constraints, which
// need residual and tangent assembled together); otherwise the residual is assembled first and the tangent
// only when the residual has not yet converged. The residual is measured against the internal force. Each
// Krylov solve is asked for at least solver.linear_tolerance and, near convergence, for ten times the
// accuracy the Newton test needs (so a loose solve does not cost an extra Newton iteration).
bool CylinderProblem::solve_step(const Loads &loads, double dt, AssemblyStats &stats) {
  trial_ = solution_;
  if (predictor_increments_ > 0 && dt > 0) trial_.add(dt / last_dt_, last_increment_);
  if (predictor_increments_ > 1 && dt > 0) {
    // Quadratic term: dt (dt + h1) times the second divided difference of the last three solutions,
    // (du1 / h1 - du0 / h0) / (h1 + h0) (du1 over h1 the last increment, du0 over h0 the one before).
    const double c = dt * (dt + last_dt_) / (last_dt_ + previous_dt_);
    trial_.add(c / last_dt_, last_increment_, -c / previous_dt_, previous_increment_);
  }
  trial_ghosted_ = trial_;
  const AffineConstraints<double> first = make_constraints(loads, false);
  const AffineConstraints<double> later = make_constraints(loads, true);
  double lacking = 0;
  for (const auto &line : first.get_lines())
    if (locally_owned_.is_element(line.index)) lacking = std::max(lacking, std::abs(line.inhomogeneity));
  const bool prescribed = Utilities::MPI::max(lacking, comm_) > 0;

  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0; it <= config_.solver.max_newton_iterations; ++it) {
    trial_ghosted_ = trial_;
    const bool homogeneous = it > 0 || !prescribed;
    const AffineConstraints<double> &constraints = homogeneous ? later : first;
    {
      const ScopedTime time(work_.assembly_time);
      stats = assemble_system(loads, dt, constraints, !homogeneous);
    }
    ++work_.newton_iterations;
    if (!stats.law_converged) return failure_reason_ = "local return map", false;
    const double residual = system_rhs_.l2_norm();
    const double target = config_.solver.newton_tolerance * stats.internal_force_scale;
    if (!std::isfinite(residual)) return failure_reason_ = "non-finite residual", false;
    if (homogeneous) {
      if (residual <= target) return true;
      if (it > 3 && residual > 10 * previous) return failure_reason_ = "diverging", false;
      const ScopedTime time(work_.assembly_time);
      assemble_tangent(constraints, tied_platen(loads));
    }
    previous = homogeneous ? residual : previous;
    if (it == config_.solver.max_newton_iterations) break;
    unsigned iterations = 0;
    const double tolerance = std::clamp(0.1 * target / residual, 1e-12, config_.solver.linear_tolerance);
    if (!solve_linear(stats.symmetric, tolerance, iterations))
      return failure_reason_ = "linear solver", false;
    constraints.distribute(newton_update_);
    trial_ += newton_update_;
  }
  failure_reason_ = "too many iterations";
  return false;
}

}  // namespace rockcreep::fem
