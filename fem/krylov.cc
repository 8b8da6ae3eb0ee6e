#include "fem/krylov.h"

#include <algorithm>

namespace rockcreep::fem {

namespace {
// A kept AMG hierarchy is rebuilt once a solve takes this many times the iterations of its first solve.
constexpr double kRebuildGrowth = 1.5;
}  // namespace

KrylovSolver::~KrylovSolver() {
  if (ksp_) KSPDestroy(&ksp_);
}

void KrylovSolver::reset() {
  if (ksp_) KSPDestroy(&ksp_);
  ksp_ = nullptr;
  fresh_preconditioner_iterations_ = last_iterations_ = 0;
}

bool KrylovSolver::rebuild_pending() const {
  return fresh_preconditioner_iterations_ > 0 &&
         last_iterations_ > kRebuildGrowth * fresh_preconditioner_iterations_;
}

void KrylovSolver::create(Mat A, MatNullSpace near_null_space, PetscInt block_size) {
  KSPCreate(comm_, &ksp_);
  KSPSetOperators(ksp_, A, A);
  PC pc;
  KSPGetPC(ksp_, &pc);
  PCSetType(pc, PCGAMG);
  if (near_null_space) {
    MatSetBlockSize(A, block_size);
    MatSetNearNullSpace(A, near_null_space);
  }
  KSPSetFromOptions(ksp_);
}

bool KrylovSolver::solve(Mat A, Vec b, Vec x, bool symmetric, double tolerance, WorkCounters &work,
                         unsigned &iterations) {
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
      const ScopedTime time(work.preconditioner_time);
      KSPSetUp(ksp_);
      PC pc;
      KSPGetPC(ksp_, &pc);
      PCSetUp(pc);
    }
    PetscErrorCode error;
    {
      const ScopedTime time(work.krylov_time);
      error = KSPSolve(ksp_, b, x);
    }
    PetscInt its = 0;
    KSPGetIterationNumber(ksp_, &its);
    KSPConvergedReason reason;
    KSPGetConvergedReason(ksp_, &reason);
    iterations = static_cast<unsigned>(its);
    work.linear_iterations += its;
    last_iterations_ = iterations;
    if (!reuse) fresh_preconditioner_iterations_ = std::max(iterations, 1u);
    if (error == 0 && reason > 0) return true;
    if (!reuse) return false;
    reuse = false;  // the kept hierarchy may no longer fit the tangent
    VecSet(x, 0.0);
  }
}

}  // namespace rockcreep::fem
