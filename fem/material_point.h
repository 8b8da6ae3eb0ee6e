// The 0-D material-point driver: the same law (fem/law.h) under homogeneous stress, integrated in time by
// SUNDIALS ARKODE (ARKStep, implicit DIRK, dense Newton) at tight tolerance. It is the fast engine for
// calibration and the reference the 3D FEM must reproduce with frictionless ends.
//
// Stress-controlled stages: the nominal stress diag(-sigma1, -sigma3, -sigma3) is given, so the effective
// stress is sigma / (1 - D) and the ODE is the law's rates. Strain-controlled stages (LoadStrain) add
// sigma1 to the state with the rate that keeps the axial strain on its prescribed path (fem/LAW.md §5).
#pragma once

#include "fem/config.h"
#include "fem/records.h"

namespace rockcreep::fem {

struct MaterialPointOptions {
  double relative_tolerance = 1e-9;
  double max_step = 0;  // s; 0: solver.max_timestep (and ramps take at least solver.min_steps_per_ramp)
};

// Runs config.protocol (config.mesh is ignored) and reports one HistorySample per ARKODE step.
Result run_material_point(const Config &config, Observer &observer, const MaterialPointOptions &options = {});

}  // namespace rockcreep::fem
