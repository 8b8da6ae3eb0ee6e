#include "fem/structure.h"

#include "fem/cylinder.h"
#include "fem/opening_problem.h"
#include "fem/run.h"
#include "fem/structure_mesh.h"

namespace rockcreep::fem {

StructureResult run_opening(const StructureConfig &config, StructureObserver &observer) {
  validate(config);
  ensure_mpi_and_petsc();
  const bool three_d = config.file_mesh.file.empty() ? config.mesh.slice_thickness > 0
                                                     : mesh_file_dimension(config.file_mesh.file) == 3;
  if (three_d) {
    OpeningProblem<3> problem(config, observer, MPI_COMM_WORLD);
    return problem.run();
  }
  OpeningProblem<2> problem(config, observer, MPI_COMM_WORLD);
  return problem.run();
}

}  // namespace rockcreep::fem
