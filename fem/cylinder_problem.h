// The 3D cylinder: a step-44-like problem class (internal to fem/; the public entry is fem/run.h).
//
// Geometry: GridGenerator::subdivided_cylinder (or, for a square section, subdivided_hyper_rectangle),
// axis x from -H/2 (end 1, boundary id 1) to +H/2 (end 2, boundary id 2), hull (lateral surface) boundary
// id 0, on a CylindricalManifold when round. Small strain, displacement field Q1 or Q2.
// Boundary conditions (continuum signs inside; sigma1, sigma3 compression positive):
//   end 1: u_x = 0;   end 2: traction -sigma1 n (stress control), or with rigid platens u_x uniform (every
//   end-2 axial dof tied to one master dof that carries the force -sigma1 A), or u_x = platen displacement
//   (strain control);   hull: traction -sigma3 n;   bonded ends: u_y = u_z = 0 on both ends;
//   frictional ends: a Coulomb shear traction at every end face point, stick by a penalty spring of
//   stiffness 10 E / h (h the cell's axial extent) up to friction x the normal pressure (taken
//   from the mean axial stress of the face's cell at the current iterate; its variation is left out of the
//   tangent);   frictionless and frictional ends: rigid-body pins at end 1, u_y = u_z = 0 on the axis and
//   u_z = 0 at (y, z) = (R, 0).
// Each time step is a global Newton solve with the consistent tangent of the law at every quadrature point,
// started from the last accepted solutions extrapolated (quadratically) to the new step.
#pragma once

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/data_out_base.h>
#include <deal.II/base/index_set.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/quadrature_point_data.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>
#include <deal.II/lac/vector.h>

#include <petscksp.h>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "fem/config.h"
#include "fem/krylov.h"
#include "fem/law.h"
#include "fem/nonlocal_drive.h"
#include "fem/records.h"
#include "protocol/monitor.h"
#include "protocol/plan.h"

namespace rockcreep::fem {

// Internal variables of one quadrature point: the state of the last accepted step and the trial state
// of the step being solved (step-44 `PointHistory`).
struct QuadraturePointData {
  LawState old_state;
  LawState new_state;
  Stress stress;                 // nominal stress of the trial state, Pa
  Tangent tangent;               // its consistent tangent, Pa
  bool symmetric = true;         // the tangent is major-symmetric
  double equivalent_stress = 0;  // Pa
  double flow_rate = 0;          // 1/s, viscoplastic increment over dt of the last update (its next guess)
  double drive_offset = 0;       // Pa, s_bar - s at the last accepted state (nonlocal damage drive)
  double wall_distance = 0;      // m, distance of the point from the lateral surface
  bool surface_cell = false;     // its cell touches the lateral surface
};

// One face quadrature point of a frictional end: the slip (u_y, u_z of the face point where its spring is
// unstretched) of the last accepted state and of the trial state, and the derivatives of the shear
// traction at the trial state: with respect to (u_y, u_z) (Pa/m; k I sticking, k r (I - d d^T) slipping)
// and, slipping, with respect to the normal pressure (friction x d, d the slip direction).
struct PlatenPoint {
  std::array<double, 2> slip_old{0, 0}, slip_new{0, 0};
  std::array<double, 3> stiffness{0, 0, 0};  // yy, yz, zz
  std::array<double, 2> per_pressure{0, 0};
};

// Boundary loads at the end of a step.
struct Loads {
  double sigma1 = 0;  // Pa, axial stress on end 2 (stress control)
  double sigma3 = 0;  // Pa, confining pressure on the hull
  bool strain_control = false;
  double platen_displacement = 0;  // m, u_x of end 2 (strain control)
};

// Sums over the quadrature points of one assembly (the state at the current Newton iterate).
struct AssemblyStats {
  double internal_force_scale = 0;  // sqrt(sum over cells |f_int,cell|^2), N
  double max_inelastic_increment = 0;
  double max_damage_increment = 0;
  double max_damage = 0;
  double integral_sigma_xx = 0;  // Pa m^3 (continuum sign)
  double integral_damage = 0;    // m^3
  double volume = 0;             // m^3
  bool law_converged = true;
  bool symmetric = true;                          // the tangent is symmetric everywhere
  double damaged_volume = 0, yielded_volume = 0;  // m^3 (Config::damage_threshold; flow active)
  double damaged_depth = 0, yielded_depth = 0;    // m from the lateral surface
  double max_surface_damage = 0;
  int slipping_points = 0;  // end face points at the friction limit
};

struct Measurements {
  double axial_stress = 0;         // Pa, compression positive (volume average of -sigma_xx)
  double axial_strain = 0;         // -, shortening positive, from the end displacements
  double lateral_strain = 0;       // -, dilation negative, mean u_r / r on the hull's mid-height half
  double platen_displacement = 0;  // m, mean u_x of end 2
  double max_damage = 0, mean_damage = 0;
  double damaged_fraction = 0, yielded_fraction = 0, damaged_depth = 0, yielded_depth = 0;
  double max_surface_damage = 0;
};

// Where each entry of each locally owned cell's matrix lies in the local value arrays of the PETSc AIJ
// tangent (the diagonal block of the owned rows and, on several ranks, their off-diagonal block), so that
// assemble_tangent adds cell matrices without MatSetValues. Built once: the sparsity pattern is fixed.
struct TangentLayout {
  bool ready = false;                              // set up (collectively: every rank at the same assembly)
  Mat diagonal = nullptr, off_diagonal = nullptr;  // blocks of the owned rows (off_diagonal: none on 1 rank)
  dealii::types::global_dof_index first_row = 0, end_row = 0;  // the owned rows
  // Per owned cell in assembly order, row-major over the cell's (i, j): for an owned row, >= 0 the index
  // into the diagonal block's values, < 0 -1 minus the index into the off-diagonal block's; for a row
  // owned by another rank, the index into ghost_values.
  std::vector<PetscInt> position;
  // Rows of owned cells that other ranks own: ghost_values holds the sum over the owned cells of each
  // of their (row, column) entries, sorted by row and column, so that the stretch for rank send_rank[k]
  // is [send_start[k], send_start[k + 1]). Each rank sends its stretches as plain values, without
  // indices: the owner learnt the entries once (setup_tangent_layout) and adds what rank receive_rank[k]
  // sends at receive_position[receive_start[k] ..) (encoded as `position`). Not PETSc's stash, which
  // would insert every cell's copy of an entry by a search in its row.
  std::vector<PetscScalar> ghost_values;
  std::vector<int> send_rank, receive_rank;
  std::vector<PetscInt> send_start, receive_start, receive_position;
  std::vector<PetscScalar> received;
};

// The time loop's state after an accepted step: what run() needs to go on from there (a checkpoint holds
// it, fem/checkpoint.h).
struct LoopState {
  std::int64_t step = 0;
  double t = 0;   // s
  double dt = 0;  // s, the next step's size
  Measurements m;
  Loads loads;
  Result result;  // at the start of the stage in progress (its outcomes are replayed into it)
  WorkCounters work;
  // The stage in progress: its index, start time, platen displacement and state at its start (its plan is
  // made again from that), every step outcome so far, and the last step's mean axial rate and middle.
  std::uint64_t stage = 0;
  double t0 = 0, platen0 = 0;
  protocol::SpecimenState stage_start;
  double lateral0 = 0;  // lateral strain at the stage's start
  std::vector<protocol::StepOutcome> outcomes;
  double last_rate = 0, last_middle = 0;
};

class CylinderProblem {
 public:
  CylinderProblem(const Config &config, Observer &observer, MPI_Comm communicator);
  CylinderProblem(const CylinderProblem &) = delete;
  CylinderProblem &operator=(const CylinderProblem &) = delete;
  // Runs the protocol from its start, or (checkpoint given) from where the checkpoint left it: rank 0
  // passes the checkpoint's bytes, the other ranks an empty string (collective).
  Result run(const std::string *checkpoint = nullptr);

 private:
  void make_grid();
  void setup_system();
  void setup_quadrature_point_history();
  void find_pins();
  void setup_linear_solver();
  dealii::AffineConstraints<double> make_constraints(const Loads &loads, bool homogeneous) const;
  AssemblyStats assemble_system(const Loads &loads, double dt, const dealii::AffineConstraints<double> &c,
                                bool with_matrix);
  // tied: the constraints tie end 2 to its master dof (condensed through AffineConstraints, not the layout).
  void assemble_tangent(const dealii::AffineConstraints<double> &c, bool tied);
  void setup_tangent_layout();
  void exchange_ghost_pattern(const std::vector<std::pair<PetscInt, PetscInt>> &entries,
                              const std::function<PetscInt(PetscInt, PetscInt)> &owned_position);
  void exchange_ghost_values(PetscScalar *diagonal_values, PetscScalar *off_values);
  void setup_platens();
  // Adds the shear tractions of the frictional end faces of `cell` to cell_rhs and, with `matrix`, their
  // tangent: from the trial displacement (update: the points' trial states are recomputed with the normal
  // pressure `pressure`) or from the stored derivatives (the tangent only). The pressure is the cell's mean
  // -sigma_xx; fe_values (reinit on the cell) and the points' tangents give its derivative.
  void add_platen_friction(const typename dealii::DoFHandler<3>::active_cell_iterator &cell,
                           const dealii::FEValues<3> &fe_values, dealii::FEFaceValues<3> &face_values,
                           bool update, double pressure, dealii::Vector<double> *cell_rhs,
                           dealii::FullMatrix<double> *matrix, int &slipping);
  bool frictional_ends() const { return !config_.mesh.bonded_ends && config_.mesh.platen_friction > 0; }
  // End 2 moves as one under stress control (rigid platens): the tied constraints of make_constraints.
  bool tied_platen(const Loads &loads) const { return config_.mesh.rigid_platens && !loads.strain_control; }
  bool solve_linear(bool symmetric, double tolerance, unsigned &iterations);
  bool solve_step(const Loads &loads, double dt, AssemblyStats &stats);
  void accept_step(double dt);
  void update_drive_offsets();
  Measurements measure(const AssemblyStats &stats) const;
  void output_results(const std::string &stem, unsigned index, double time);
  void emit_sample(std::int64_t step, double time, int stage, const Loads &loads, const Measurements &m);
  // Checkpoints (fem/cylinder_checkpoint.cc): this rank's part, and the whole checkpoint (on rank 0; empty
  // elsewhere; collective). restore_checkpoint takes rank 0's bytes and gives every rank its part and the
  // loop state (collective); throws CheckpointError on a checkpoint of another run.
  std::string save_rank_state() const;
  void restore_rank_state(const std::string &bytes);
  std::string save_checkpoint(const LoopState &loop) const;
  void restore_checkpoint(const std::string &bytes, LoopState &loop);

  const Config config_;
  Observer &observer_;
  MPI_Comm comm_;
  dealii::ConditionalOStream pcout_;
  const ViscoplasticDamageLaw law_;

  dealii::parallel::distributed::Triangulation<3> triangulation_;
  const dealii::FESystem<3> fe_;
  const dealii::MappingQ<3> mapping_;
  dealii::DoFHandler<3> dof_handler_;
  const dealii::QGauss<3> quadrature_;
  const dealii::QGauss<2> face_quadrature_;
  dealii::IndexSet locally_owned_, locally_relevant_;

  dealii::IndexSet end1_axial_, end2_axial_, end_radial_;  // locally relevant constrained dofs
  std::vector<dealii::types::global_dof_index> pins_;      // rigid-body pins (frictionless ends)
  // Rigid platens: the end-2 axial dof every other one is tied to (the lowest index, the same on every
  // rank) and the area of end 2 (m^2).
  dealii::types::global_dof_index platen_master_ = dealii::numbers::invalid_dof_index;
  double end2_area_ = 0;
  // Frictional ends: per locally owned cell (active index) the offset of its first platen point in
  // platen_points_ (face by face, face quadrature order), or -1.
  std::vector<long> platen_offset_;
  std::vector<PlatenPoint> platen_points_;

  dealii::PETScWrappers::MPI::SparseMatrix system_matrix_;
  TangentLayout tangent_layout_;
  dealii::PETScWrappers::MPI::Vector system_rhs_, newton_update_;
  dealii::PETScWrappers::MPI::Vector solution_;       // accepted displacement (owned)
  dealii::PETScWrappers::MPI::Vector trial_;          // Newton iterate (owned)
  dealii::PETScWrappers::MPI::Vector trial_ghosted_;  // Newton iterate (relevant, read-only)
  dealii::PETScWrappers::MPI::Vector solution_ghosted_;
  // Predictor of a step: the displacement extrapolated from the last accepted increments (quadratically
  // through the last three accepted solutions where the stage has two increments, linearly where it has
  // one). Valid within a stage (a stage change alters how the loads evolve).
  dealii::PETScWrappers::MPI::Vector last_increment_, previous_increment_;
  double last_dt_ = 0, previous_dt_ = 0;
  unsigned predictor_increments_ = 0;  // how many of the two increments are valid in this stage

  dealii::CellDataStorage<typename dealii::Triangulation<3>::cell_iterator, QuadraturePointData>
      quadrature_point_history_;

  KrylovSolver krylov_;                      // with its AMG preconditioner, kept across solves
  std::unique_ptr<NonlocalDrive> nonlocal_;  // material.nonlocal_length > 0 only
  WorkCounters work_;

  std::vector<dealii::XDMFEntry> xdmf_entries_;  // one per field output so far
  unsigned output_index_ = 0;
  std::vector<HistorySample> samples_;  // every sample reported so far (a checkpoint holds them)
  bool stop_latched_ = false;           // a stop was requested; it takes effect at a Krylov restart point
  std::string failure_reason_;          // why the last solve_step returned false
};

}  // namespace rockcreep::fem
