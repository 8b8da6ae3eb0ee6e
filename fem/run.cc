#include "fem/run.h"

#include "fem/cylinder.h"

namespace rockcreep::fem {

Result run(const Config &config, Observer &observer) {
  validate(config);
  ensure_mpi_and_petsc();
  return run_cylinder(config, observer, MPI_COMM_WORLD);
}

}  // namespace rockcreep::fem
