#include "fem/tao_least_squares.h"

#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>

#include <petsctao.h>

namespace rockcreep::fem {

void ensure_mpi_and_petsc();  // fem/cylinder_run.cc

namespace {

void check(PetscErrorCode e, const char *what) {
  if (e != 0)
    throw std::runtime_error(std::string("PETSc TAO: ") + what + " failed (error " + std::to_string(e) + ")");
}

struct Context {
  const std::function<void(const std::vector<double> &, std::vector<double> &)> *residual;
  const std::function<void(int, double, const std::vector<double> &)> *on_iteration;
  int n = 0, m = 0;
  int evaluations = 0;
  std::vector<double> x, r, best_x, best_r;
  double best = std::numeric_limits<double>::infinity();
  std::exception_ptr error;
};

PetscErrorCode evaluate(Tao, Vec X, Vec F, void *ctx) {
  auto &c = *static_cast<Context *>(ctx);
  const PetscScalar *xv;
  PetscCall(VecGetArrayRead(X, &xv));
  for (int i = 0; i < c.n; ++i) c.x[i] = xv[i];
  PetscCall(VecRestoreArrayRead(X, &xv));
  c.r.assign(c.m, 0.0);
  if (!c.error) {
    try {
      (*c.residual)(c.x, c.r);
    } catch (...) {
      c.error = std::current_exception();
    }
  }
  // After an error TAO is told nothing is left to gain (a zero residual ends it at once).
  if (c.error) c.r.assign(c.m, 0.0);
  ++c.evaluations;
  double norm = 0;
  for (double v : c.r) norm += v * v;
  norm = std::sqrt(norm);
  if (!c.error && std::isfinite(norm) && norm < c.best) c.best = norm, c.best_x = c.x, c.best_r = c.r;
  PetscScalar *fv;
  PetscCall(VecGetArray(F, &fv));
  for (int i = 0; i < c.m; ++i) fv[i] = std::isfinite(c.r[i]) ? c.r[i] : 1e6;
  PetscCall(VecRestoreArray(F, &fv));
  return 0;
}

PetscErrorCode monitor(Tao tao, void *ctx) {
  auto &c = *static_cast<Context *>(ctx);
  PetscInt it;
  PetscReal f, gnorm, cnorm, xdiff;
  TaoConvergedReason reason;
  PetscCall(TaoGetSolutionStatus(tao, &it, &f, &gnorm, &cnorm, &xdiff, &reason));
  if (*c.on_iteration && !c.best_x.empty()) (*c.on_iteration)(static_cast<int>(it), c.best, c.best_x);
  return 0;
}

}  // namespace

TaoLeastSquaresResult tao_least_squares(
    const std::function<void(const std::vector<double> &, std::vector<double> &)> &residual,
    const std::vector<double> &x0, const std::vector<double> &lower, const std::vector<double> &upper, int m,
    const TaoLeastSquaresOptions &options,
    const std::function<void(int, double, const std::vector<double> &)> &on_iteration) {
  const int n = static_cast<int>(x0.size());
  if (n < 1 || m < 1) throw std::invalid_argument("tao_least_squares: no parameters or no residuals");
  if (static_cast<int>(lower.size()) != n || static_cast<int>(upper.size()) != n)
    throw std::invalid_argument("tao_least_squares: bounds differ in size from x0");
  ensure_mpi_and_petsc();
  Context c;
  c.residual = &residual;
  c.on_iteration = &on_iteration;
  c.n = n, c.m = m;
  c.x.assign(n, 0.0);

  Tao tao = nullptr;
  Vec x = nullptr, f = nullptr, xl = nullptr, xu = nullptr;
  auto cleanup = [&] {
    if (tao) TaoDestroy(&tao);
    for (Vec *v : {&x, &f, &xl, &xu})
      if (*v) VecDestroy(v);
  };
  TaoLeastSquaresResult out;
  try {
    check(VecCreateSeq(PETSC_COMM_SELF, n, &x), "VecCreateSeq");
    check(VecDuplicate(x, &xl), "VecDuplicate");
    check(VecDuplicate(x, &xu), "VecDuplicate");
    check(VecCreateSeq(PETSC_COMM_SELF, m, &f), "VecCreateSeq");
    for (int i = 0; i < n; ++i) {
      check(VecSetValue(x, i, x0[i], INSERT_VALUES), "VecSetValue");
      check(VecSetValue(xl, i, lower[i], INSERT_VALUES), "VecSetValue");
      check(VecSetValue(xu, i, upper[i], INSERT_VALUES), "VecSetValue");
    }
    for (Vec v : {x, xl, xu}) {
      check(VecAssemblyBegin(v), "VecAssemblyBegin");
      check(VecAssemblyEnd(v), "VecAssemblyEnd");
    }
    check(TaoCreate(PETSC_COMM_SELF, &tao), "TaoCreate");
    check(TaoSetType(tao, options.method.c_str()), ("TaoSetType " + options.method).c_str());
    check(TaoSetSolution(tao, x), "TaoSetSolution");
    check(TaoSetResidualRoutine(tao, f, evaluate, &c), "TaoSetResidualRoutine");
    check(TaoSetVariableBounds(tao, xl, xu), "TaoSetVariableBounds");
    check(TaoSetMaximumFunctionEvaluations(tao, options.max_evaluations), "TaoSetMaximumFunctionEvaluations");
    check(TaoSetMaximumIterations(tao, options.max_evaluations), "TaoSetMaximumIterations");
    check(TaoSetTolerances(tao, options.gradient_tolerance, 0, 0), "TaoSetTolerances");
    check(TaoSetMonitor(tao, monitor, &c, nullptr), "TaoSetMonitor");
    // The initial trust radius through the options database, under a prefix of this solver's own.
    check(TaoSetOptionsPrefix(tao, "rockcreep_fit_"), "TaoSetOptionsPrefix");
    const std::string radius = std::to_string(options.initial_radius);
    check(PetscOptionsSetValue(nullptr, "-rockcreep_fit_tao_pounders_delta", radius.c_str()),
          "PetscOptionsSetValue");
    check(TaoSetFromOptions(tao), "TaoSetFromOptions");
    check(TaoSolve(tao), "TaoSolve");
    if (c.error) std::rethrow_exception(c.error);
    TaoConvergedReason reason;
    PetscInt it;
    check(TaoGetConvergedReason(tao, &reason), "TaoGetConvergedReason");
    check(TaoGetIterationNumber(tao, &it), "TaoGetIterationNumber");
    out.reason = TaoConvergedReasons[reason];
    out.iterations = static_cast<int>(it);
  } catch (...) {
    cleanup();
    throw;
  }
  cleanup();
  out.evaluations = c.evaluations;
  out.x = c.best_x.empty() ? x0 : c.best_x;
  out.residual = c.best_r;
  out.norm = c.best;
  return out;
}

}  // namespace rockcreep::fem
