// The circular opening in generalised plane strain, as a 2D section or a 3D slice (internal to fem/; the
// public entry is fem/structure.h; the model is described in fem/STRUCTURES.md).
//
// 2D cells in the section (x, y) carry a displacement with three components u_x, u_y, u_z(x, y): the strain
// is the 3D symmetric gradient with d/dz = 0, so eps_zz = 0 (plane strain along the axis) and the
// antiplane shears eps_xz, eps_yz come from u_z. An in-situ stress of any orientation is then carried
// exactly. A slice (dim 3) extrudes the section over mesh.slice_thickness with u_z = 0 on both faces.
// Boundary ids: 1 the wall (r = a), 2 the outer circle (r = R). Loads are tractions on both: the in-situ
// stress on the outer circle; on the wall (1 - x) sigma0 n - x p n with x the excavated fraction and p the
// support pressure. Constraints of the point symmetry at the outer circle remove the rigid-body modes (they
// carry no load: both tractions are self-equilibrated).
// A mesh from a file (config.file_mesh) replaces the log-polar grid: its boundary ids take the roles the
// configuration gives them (excavation as the wall, far field as the outer circle, fixed and roller
// boundaries constrained), its monitored points replace the wall points; a 3D mesh is a full 3D model.
#pragma once

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/quadrature_point_data.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>

#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "fem/krylov.h"
#include "fem/law.h"
#include "fem/structure.h"

namespace rockcreep::fem {

struct OpeningPointData {
  LawState old_state, new_state;
  Stress stress;  // nominal stress of the trial state, Pa (continuum signs)
  Tangent tangent;
  bool symmetric = true;
  double equivalent_stress = 0;
  double flow_rate = 0;               // 1/s, the last step's viscoplastic increment over dt
  double viscoplastic_increment = 0;  // of the trial state
  double radius = 0;                  // m, distance of the point from the axis
  bool wall_cell = false;             // the point's cell touches the wall
};

// Wall loads at the end of a step.
struct WallLoads {
  double excavated = 0;  // x in [0, 1]
  double pressure = 0;   // Pa, support pressure (compression positive)
};

struct OpeningStats {
  double internal_force_scale = 0;
  double max_inelastic_increment = 0, max_damage_increment = 0;
  double max_damage = 0, max_wall_damage = 0;
  double damaged_depth = 0, yielded_depth = 0;      // m
  double damaged_measure = 0, yielded_measure = 0;  // m^2 (section) or m^3
  bool law_converged = true, symmetric = true;
};

template <int dim>
class OpeningProblem {
 public:
  OpeningProblem(const StructureConfig &config, StructureObserver &observer, MPI_Comm communicator);
  StructureResult run();

 private:
  void make_grid();
  void setup_system();
  void setup_linear_solver();
  dealii::AffineConstraints<double> make_constraints() const;
  OpeningStats assemble(const WallLoads &loads, double dt, bool with_matrix);
  bool solve_step(const WallLoads &loads, double dt, OpeningStats &stats);
  void accept_step(double dt);
  std::vector<double> wall_convergence() const;
  std::vector<std::array<double, 3>> point_displacements() const;  // a mesh from a file: its points'
  void emit_profile(int stage, double time);
  void output_fields(const std::string &stem, double time);

  const StructureConfig config_;
  const bool from_file_;  // config_.file_mesh: the grid and the boundary roles come from a gmsh file
  MeshFileInfo mesh_info_;
  std::map<dealii::types::boundary_id, BoundaryRole> roles_;  // the log-polar grid: 1 wall, 2 outer circle
  StructureObserver &observer_;
  MPI_Comm comm_;
  const ViscoplasticDamageLaw law_;
  Stress in_situ_;         // config_.in_situ as a tensor
  Strain initial_strain_;  // total strain of the in-situ state at zero displacement

  dealii::parallel::distributed::Triangulation<dim> triangulation_;
  const dealii::FESystem<dim> fe_;
  const dealii::MappingQ<dim> mapping_;
  dealii::DoFHandler<dim> dof_handler_;
  const dealii::QGauss<dim> quadrature_;
  const dealii::QGauss<dim - 1> face_quadrature_;
  dealii::IndexSet locally_owned_, locally_relevant_;
  std::vector<dealii::types::global_dof_index>
      axis_dofs_;  // x, y, z dofs of (R, 0), (-R, 0), (0, R), (0, -R) (point-symmetry constraints)
  dealii::types::global_dof_index pin_dof_ = dealii::numbers::invalid_dof_index;  // u_z held at one vertex
  // Per wall (or monitored) point: its (x, y, z) dofs where this rank owns them, else invalid.
  std::vector<std::array<dealii::types::global_dof_index, 3>> wall_dofs_;
  dealii::AffineConstraints<double> constraints_;

  dealii::PETScWrappers::MPI::SparseMatrix system_matrix_;
  dealii::PETScWrappers::MPI::Vector system_rhs_, newton_update_, solution_, trial_, last_increment_;
  dealii::PETScWrappers::MPI::Vector trial_ghosted_, solution_ghosted_;
  double last_dt_ = 0;
  bool predictor_valid_ = false;
  KrylovSolver krylov_;
  WorkCounters work_;
  dealii::CellDataStorage<typename dealii::Triangulation<dim>::cell_iterator, OpeningPointData> history_;

  std::vector<std::pair<double, std::string>> pvd_records_;
  unsigned output_index_ = 0;
  std::string failure_reason_;
};

}  // namespace rockcreep::fem
