#include "fem/structure.h"

#include "fem/cylinder.h"
#include "fem/opening_problem.h"
#include "fem/run.h"

namespace rockcreep::fem {

StructureResult run_opening(const StructureConfig &config, StructureObserver &observer) {
  validate(config);
  ensure_mpi_and_petsc();
  if (config.mesh.slice_thickness > 0) {
    OpeningProblem<3> problem(config, observer, MPI_COMM_WORLD);
    return problem.run();
  }
  OpeningProblem<2> problem(config, observer, MPI_COMM_WORLD);
  return problem.run();
}

}  // namespace rockcreep::fem
