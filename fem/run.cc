#include "fem/run.h"

#include <cstdlib>

#include "fem/cylinder.h"

namespace rockcreep::fem {

Result run(const Config &config, Observer &observer) {
  validate(config);
  ensure_mpi_and_petsc();
  return run_cylinder(config, observer, MPI_COMM_WORLD);
}

Result resume(const Config &config, Observer &observer, const std::string &checkpoint) {
  validate(config);
  ensure_mpi_and_petsc();
  return resume_cylinder(config, observer, MPI_COMM_WORLD, checkpoint);
}

World world() {
  ensure_mpi_and_petsc();
  World w;
  MPI_Comm_rank(MPI_COMM_WORLD, &w.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &w.size);
  return w;
}

bool broadcast_from_root(bool value) {
  int v = value ? 1 : 0;
  MPI_Bcast(&v, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return v == 1;
}

void abort_world(int exit_code) {
  MPI_Abort(MPI_COMM_WORLD, exit_code);
  std::abort();  // MPI_Abort does not return; this keeps [[noreturn]] honest
}

}  // namespace rockcreep::fem
