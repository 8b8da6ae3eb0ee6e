// What the FEM reports. Column names and signs match the DEM's (dem/records.h).
#pragma once

#include <cstdint>
#include <string>

#include "protocol/stage.h"

namespace rockcreep::fem {

struct HistorySample {
  std::int64_t step = 0;
  double time = 0;  // s
  int stage = 0;
  double axial_stress = 0;       // Pa, compression positive
  double confining_stress = 0;   // Pa
  double axial_strain = 0;       // -, shortening positive
  double lateral_strain = 0;     // -, dilation negative
  double volumetric_strain = 0;  // axial + 2 lateral
  double max_damage = 0;         // -
  double mean_damage = 0;        // -
  // Zones (Config::damage_threshold): volume fractions of the points at or above the threshold damage and
  // of those whose viscoplastic flow is active, the farthest such points from the lateral surface (m; 0:
  // none), and the largest damage in the cells that touch the lateral surface.
  double damaged_fraction = 0, yielded_fraction = 0;
  double damaged_depth = 0, yielded_depth = 0;
  double max_surface_damage = 0;
};

using protocol::RunStatus;  // protocol/stage.h

struct Result {
  RunStatus status = RunStatus::Completed;
  double time_to_failure = -1;             // s from the start of the hold stage that failed, -1 if none
  double peak_axial_stress = 0;            // Pa (LoadStrain)
  double min_axial_strain_rate = 0;        // 1/s
  double secondary_axial_strain_rate = 0;  // 1/s
  double min_lateral_strain_rate = 0;      // 1/s
  double secondary_lateral_strain_rate = 0;
  std::int64_t dofs = 0;
  std::int64_t steps = 0;
  double wall_time = 0;  // s
  // Where the work went (all ranks do the same iterations; times are rank 0's).
  std::int64_t newton_iterations = 0;  // global Newton iterations, rejected steps included
  std::int64_t linear_iterations = 0;  // Krylov iterations summed over the Newton iterations
  double assembly_time = 0;            // s, residual and tangent (the law at every quadrature point)
  double preconditioner_time = 0;      // s, AMG set-up
  double krylov_time = 0;              // s, Krylov iterations
};

class Observer {
 public:
  virtual ~Observer() = default;
  virtual void on_sample(const HistorySample &) {}
  virtual void on_message(const std::string &) {}
  // Called with the path stem the engine should write fields to, or empty for no fields.
  virtual std::string field_output_stem() { return {}; }
  virtual bool stop_requested() { return false; }
  // Checkpoints (fem/checkpoint.h; the 3D cylinder): true (on every rank alike) makes the engine take one
  // at least every solver.checkpoint_interval s of wall time and when the run stops; rank 0's observer
  // gets each one whole (every rank's part), to keep for fem::resume.
  virtual bool wants_checkpoints() { return false; }
  virtual void on_checkpoint(const std::string &) {}
};

}  // namespace rockcreep::fem
