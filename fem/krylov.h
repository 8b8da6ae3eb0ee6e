// The Krylov solver of the FEM's Newton iterations: CG where the tangent is symmetric, right-preconditioned
// GMRES(200) otherwise, with smoothed-aggregation AMG (PETSc GAMG) kept across solves while it serves
// (shared by the 3D cylinder and the opening).
#pragma once

#include <deal.II/base/timer.h>

#include <petscksp.h>

#include <cstdint>

namespace rockcreep::fem {

// Work counters of a run (Result reports them).
struct WorkCounters {
  std::int64_t newton_iterations = 0, linear_iterations = 0;
  double assembly_time = 0, preconditioner_time = 0, krylov_time = 0;  // s
};

// Adds the wall time of its scope to `sum`.
struct ScopedTime {
  explicit ScopedTime(double &sum) : sum(sum) {}
  ~ScopedTime() { sum += timer.wall_time(); }
  ScopedTime(const ScopedTime &) = delete;
  ScopedTime &operator=(const ScopedTime &) = delete;
  double &sum;
  dealii::Timer timer;
};

class KrylovSolver {
 public:
  explicit KrylovSolver(MPI_Comm communicator) : comm_(communicator) {}
  ~KrylovSolver();
  KrylovSolver(const KrylovSolver &) = delete;
  KrylovSolver &operator=(const KrylovSolver &) = delete;

  bool ready() const { return ksp_ != nullptr; }
  // Drops the solver and its AMG hierarchy: the next solve needs create() again, as a new solver does.
  void reset();
  // The next solve would build a new AMG hierarchy anyway (its iterations have grown past the limit).
  bool rebuild_pending() const;
  // Creates the solver for matrices shaped as A; `near_null_space` (may be null) is given to the AMG
  // (the rigid-body modes of the mesh), with the block size of A's nodes.
  void create(Mat A, MatNullSpace near_null_space, PetscInt block_size);
  // Solves A x = b to a drop of the true residual by `tolerance`. The AMG hierarchy is kept until a
  // solve takes more than 1.5 times the Krylov iterations of the first solve with it; a solve that fails
  // with a kept hierarchy is repeated with a new one. PETSC_OPTIONS in the environment overrides the
  // choices at every solve.
  bool solve(Mat A, Vec b, Vec x, bool symmetric, double tolerance, WorkCounters &work, unsigned &iterations);

 private:
  MPI_Comm comm_;
  KSP ksp_ = nullptr;
  unsigned fresh_preconditioner_iterations_ = 0, last_iterations_ = 0;
};

}  // namespace rockcreep::fem
