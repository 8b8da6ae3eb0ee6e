// Cylinder problem, part 3: Krylov solve of the linearised system and the global Newton iteration.
#include <deal.II/lac/petsc_precondition.h>
#include <deal.II/lac/petsc_solver.h>
#include <deal.II/lac/solver_control.h>

#include <petscsys.h>

#include <cmath>

#include "fem/cylinder_problem.h"

namespace rockcreep::fem {

using namespace dealii;

// CG where the tangent is symmetric (elastic, Kelvin-only points), GMRES otherwise; BoomerAMG in both.
// The Krylov solve stops when the residual has dropped by solver.linear_tolerance from its start, in the
// norm the solver monitors (CG: the preconditioned "natural" norm, whose scale is not that of the
// residual, so no absolute threshold would do). Newton's own residual test decides the accuracy.
// BoomerAMG as for 3D elasticity: HMIS coarsening with extended+i interpolation (at most 4 entries per
// row) keeps the hierarchy light: on a 33,363-DoF cylinder a solve took 5 s instead of 13 s with the
// default Falgout coarsening and classical interpolation (aggressive coarsening tripled the iterations).
bool CylinderProblem::solve_linear(bool symmetric, unsigned &iterations) {
  const double rhs_norm = system_rhs_.l2_norm();
  newton_update_ = 0;
  if (rhs_norm == 0) {
    iterations = 0;
    return true;
  }
  ReductionControl control(5000, 0.0, config_.solver.linear_tolerance);
  static const bool hypre_options = [] {
    PetscOptionsSetValue(nullptr, "-pc_hypre_boomeramg_coarsen_type", "HMIS");
    PetscOptionsSetValue(nullptr, "-pc_hypre_boomeramg_interp_type", "ext+i");
    PetscOptionsSetValue(nullptr, "-pc_hypre_boomeramg_P_max", "4");
    return true;
  }();
  (void)hypre_options;
  PETScWrappers::PreconditionBoomerAMG::AdditionalData amg_data;
  amg_data.symmetric_operator = symmetric;
  amg_data.strong_threshold = 0.5;  // 3D elasticity
  PETScWrappers::PreconditionBoomerAMG amg(system_matrix_, amg_data);
  try {
    if (symmetric) {
      PETScWrappers::SolverCG solver(control, comm_);
      solver.solve(system_matrix_, newton_update_, system_rhs_, amg);
    } else {
      PETScWrappers::SolverGMRES::AdditionalData gmres_data(200);
      PETScWrappers::SolverGMRES solver(control, comm_, gmres_data);
      solver.solve(system_matrix_, newton_update_, system_rhs_, amg);
    }
  } catch (const std::exception &) {
    iterations = control.last_step();
    return false;
  }
  iterations = control.last_step();
  return true;
}

// One time step: Newton from the accepted solution to equilibrium at `loads` over `dt`. The first iterate
// takes the change of the prescribed displacements; the residual is measured against the internal force.
bool CylinderProblem::solve_step(const Loads &loads, double dt, AssemblyStats &stats) {
  const AffineConstraints<double> first = make_constraints(loads, false);
  const AffineConstraints<double> later = make_constraints(loads, true);
  trial_ = solution_;
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0; it <= config_.solver.max_newton_iterations; ++it) {
    trial_ghosted_ = trial_;
    const AffineConstraints<double> &constraints = it == 0 ? first : later;
    stats = assemble_system(loads, dt, constraints);
    if (!stats.law_converged) return failure_reason_ = "local return map", false;
    const double residual = system_rhs_.l2_norm();
    if (!std::isfinite(residual)) return failure_reason_ = "non-finite residual", false;
    if (it > 0) {
      if (residual <= config_.solver.newton_tolerance * stats.internal_force_scale) return true;
      if (it > 3 && residual > 10 * previous) return failure_reason_ = "diverging", false;
    }
    previous = it > 0 ? residual : previous;
    if (it == config_.solver.max_newton_iterations) break;
    unsigned iterations = 0;
    if (!solve_linear(stats.symmetric, iterations)) return failure_reason_ = "linear solver", false;
    constraints.distribute(newton_update_);
    trial_ += newton_update_;
  }
  failure_reason_ = "too many iterations";
  return false;
}

}  // namespace rockcreep::fem
