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

namespace {
// Adds the wall time of its scope to `sum`.
struct ScopedTime {
  explicit ScopedTime(double &sum) : sum(sum) {}
  ~ScopedTime() { sum += timer.wall_time(); }
  double &sum;
  Timer timer;
};
}  // namespace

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

  KSPCreate(comm_, &ksp_);
  KSPSetOperators(ksp_, A, A);
  PC pc;
  KSPGetPC(ksp_, &pc);
  PCSetType(pc, PCGAMG);
  if (interleaved) {
    Vec coordinates;
    VecCreateMPI(comm_, static_cast<PetscInt>(component.size()), PETSC_DETERMINE, &coordinates);
    VecSetBlockSize(coordinates, 3);
    PetscScalar *c;
    VecGetArray(coordinates, &c);
    for (std::size_t k = 0; k < component.size(); ++k) c[k] = points.at(first + k)[component[k]];
    VecRestoreArray(coordinates, &c);
    MatSetBlockSize(A, 3);
    MatNullSpace rigid;
    MatNullSpaceCreateRigidBody(coordinates, &rigid);
    MatSetNearNullSpace(A, rigid);
    MatNullSpaceDestroy(&rigid);
    VecDestroy(&coordinates);
  } else {
    observer_.on_message("fem: dofs not node-interleaved: AMG without rigid-body modes");
  }
  KSPSetFromOptions(ksp_);
}

// The AMG hierarchy is kept across Newton iterations and time steps (the tangent changes slowly while
// the specimen creeps) until a solve takes more than kRebuildGrowth times the Krylov iterations of the
// first solve with it; the next solve then builds a new one. A solve that fails with a kept hierarchy is
// repeated with a new one. The matrix is always the current tangent.
bool CylinderProblem::solve_linear(bool symmetric, double tolerance, unsigned &iterations) {
  constexpr double kRebuildGrowth = 1.5;
  const double rhs_norm = system_rhs_.l2_norm();
  newton_update_ = 0;
  iterations = 0;
  if (rhs_norm == 0) return true;
  if (!ksp_) setup_linear_solver();
  Mat A = system_matrix_;
  KSPSetOperators(ksp_, A, A);
  KSPSetType(ksp_, symmetric ? KSPCG : KSPGMRES);
  if (!symmetric) {
    KSPGMRESSetRestart(ksp_, 200);
    KSPSetPCSide(ksp_, PC_RIGHT);
  } else {
    KSPSetPCSide(ksp_, PC_LEFT);
  }
  KSPSetNormType(ksp_, KSP_NORM_UNPRECONDITIONED);  // the tolerance is on the true residual
  KSPSetTolerances(ksp_, tolerance, 0.0, PETSC_DEFAULT, 5000);
  KSPSetFromOptions(ksp_);
  bool reuse = fresh_preconditioner_iterations_ > 0 &&
               last_iterations_ <= kRebuildGrowth * fresh_preconditioner_iterations_;
  for (;;) {
    KSPSetReusePreconditioner(ksp_, reuse ? PETSC_TRUE : PETSC_FALSE);
    {
      const ScopedTime time(work_.preconditioner_time);
      KSPSetUp(ksp_);
      PC pc;
      KSPGetPC(ksp_, &pc);
      PCSetUp(pc);
    }
    PetscErrorCode error;
    {
      const ScopedTime time(work_.krylov_time);
      error = KSPSolve(ksp_, system_rhs_, newton_update_);
    }
    PetscInt its = 0;
    KSPGetIterationNumber(ksp_, &its);
    KSPConvergedReason reason;
    KSPGetConvergedReason(ksp_, &reason);
    iterations = static_cast<unsigned>(its);
    work_.linear_iterations += its;
    last_iterations_ = iterations;
    if (!reuse) fresh_preconditioner_iterations_ = std::max(iterations, 1u);
    if (error == 0 && reason > 0) return true;
    if (!reuse) return false;
    reuse = false;  // the kept hierarchy may no longer fit the tangent
    newton_update_ = 0;
  }
}

CylinderProblem::~CylinderProblem() {
  if (ksp_) KSPDestroy(&ksp_);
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
      assemble_tangent(constraints);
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
