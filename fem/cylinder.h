// The 3D cylinder model as a function (light header: no deal.II). fem::run calls it on MPI_COMM_WORLD.
#pragma once

#include <mpi.h>

#include <string>

#include "fem/config.h"
#include "fem/records.h"

namespace rockcreep::fem {

// Runs config.protocol on the cylinder distributed over `communicator` (MPI and PETSc initialised).
Result run_cylinder(const Config &config, Observer &observer, MPI_Comm communicator);
// Continues a run from its checkpoint (fem/checkpoint.h; rank 0: its bytes, other ranks: empty).
Result resume_cylinder(const Config &config, Observer &observer, MPI_Comm communicator,
                       const std::string &checkpoint);

// Initialises MPI and PETSc once if the caller has not (a static guard finalises them at exit).
void ensure_mpi_and_petsc();

}  // namespace rockcreep::fem
