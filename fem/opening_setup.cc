// Opening, part 1: the log-polar mesh, degrees of freedom, pins, and the AMG's rigid-body modes.
#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/grid/tria_description.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparsity_tools.h>

#include <cmath>
#include <map>

#include "fem/opening_problem.h"
#include "fem/structure_mesh.h"

namespace rockcreep::fem {

using namespace dealii;

template <int dim>
OpeningProblem<dim>::OpeningProblem(const StructureConfig &config, StructureObserver &observer,
                                    MPI_Comm communicator)
    : config_(config),
      from_file_(!config.file_mesh.file.empty()),
      observer_(observer),
      comm_(communicator),
      law_(config.material),
      triangulation_(communicator),
      fe_(FE_Q<dim>(config.mesh.degree), 3),
      mapping_(config.mesh.degree),
      dof_handler_(triangulation_),
      quadrature_(config.mesh.degree + 1),
      face_quadrature_(config.mesh.degree + 1),
      krylov_(communicator) {
  const StressTensor &t = config.in_situ;
  in_situ_[0][0] = t.xx, in_situ_[1][1] = t.yy, in_situ_[2][2] = t.zz;
  in_situ_[0][1] = t.xy, in_situ_[0][2] = t.xz, in_situ_[1][2] = t.yz;
  // The in-situ state at zero displacement: its elastic strain plus the Kelvin strain in equilibrium with
  // its deviator (the rock has long been at rest under it), so the first step starts from sigma0.
  const Stress &s0 = in_situ_;
  const Strain kelvin = 1.5 / config.material.primary_modulus * deviator(s0);
  initial_strain_ = law_.elastic_strain(s0) + kelvin;
  if (from_file_)
    for (const auto &[id, role] : config.file_mesh.boundaries) roles_[id] = role;
  else
    roles_ = {{1, BoundaryRole::Excavation}, {2, BoundaryRole::FarField}};
}

namespace {
// The point (x, y) of the section (z = 0 in a slice).
template <int dim>
Point<dim> section_point(double x, double y) {
  Point<dim> p;
  p[0] = x, p[1] = y;
  return p;
}
}  // namespace

// Rings at r_i = a (R/a)^(i/n_r) and spokes at theta_j = 2 pi j / n_theta, with n_r chosen so that the
// cells are about square (d ln r = d theta); periodic in theta. A slice extrudes that section over its
// thickness. The cells and both circles follow a polar (cylindrical) manifold, so refinement and the
// degree-p mapping keep them round. Boundary ids: 1 the wall, 2 the outer circle, 3 and 4 the faces
// z = 0 and z = thickness of a slice.
// A mesh from a file: read into a serial triangulation, checked (fem/structure_mesh.h), copied into the
// distributed one as its coarse mesh and refined; its cells stay straight-sided.
template <int dim>
void OpeningProblem<dim>::make_grid() {
  const OpeningMesh &mesh = config_.mesh;
  if (from_file_) {
    Triangulation<dim> serial;
    read_mesh_file(config_.file_mesh.file, serial);
    mesh_info_ = inspect_mesh(config_, serial);
    triangulation_.copy_triangulation(serial);
    triangulation_.refine_global(mesh.refinements);
    return;
  }
  const unsigned n_theta = static_cast<unsigned>(mesh.circumferential_cells);
  const double log_ratio = std::log(mesh.outer_radius / mesh.radius);
  const unsigned n_r = std::max(1u, static_cast<unsigned>(std::lround(log_ratio * n_theta / (2 * M_PI))));
  std::vector<Point<2>> vertices;
  for (unsigned i = 0; i <= n_r; ++i) {
    const double r = mesh.radius * std::exp(log_ratio * i / n_r);
    for (unsigned j = 0; j < n_theta; ++j) {
      const double theta = 2 * M_PI * j / n_theta;
      vertices.emplace_back(r * std::cos(theta), r * std::sin(theta));
    }
  }
  std::vector<CellData<2>> cells;
  for (unsigned i = 0; i < n_r; ++i)
    for (unsigned j = 0; j < n_theta; ++j) {
      CellData<2> c;
      const unsigned j1 = (j + 1) % n_theta;
      c.vertices = {i * n_theta + j, (i + 1) * n_theta + j, i * n_theta + j1, (i + 1) * n_theta + j1};
      cells.push_back(c);
    }
  Triangulation<2> section;
  section.create_triangulation(vertices, cells, SubCellData());
  if constexpr (dim == 2) {
    triangulation_.copy_triangulation(section);
  } else {
    Triangulation<3> slice;
    GridGenerator::extrude_triangulation(section, static_cast<unsigned>(mesh.slice_cells) + 1,
                                         mesh.slice_thickness, slice);
    triangulation_.copy_triangulation(slice);
  }
  const double middle = std::sqrt(mesh.radius * mesh.outer_radius), tol = 1e-9 * mesh.outer_radius;
  for (const auto &cell : triangulation_.active_cell_iterators())
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      const Point<dim> c = cell->face(f)->center();
      types::boundary_id id = std::hypot(c[0], c[1]) < middle ? 1 : 2;
      if (dim == 3 && std::abs(c[dim - 1]) < tol) id = 3;
      if (dim == 3 && std::abs(c[dim - 1] - mesh.slice_thickness) < tol) id = 4;
      cell->face(f)->set_boundary_id(id);
    }
  triangulation_.set_all_manifold_ids(0);
  if constexpr (dim == 2)
    triangulation_.set_manifold(0, SphericalManifold<2>(Point<2>()));
  else
    triangulation_.set_manifold(0, CylindricalManifold<3>(2));
  triangulation_.refine_global(mesh.refinements);
}

template <int dim>
void OpeningProblem<dim>::setup_system() {
  dof_handler_.distribute_dofs(fe_);
  locally_owned_ = dof_handler_.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(dof_handler_, locally_relevant_);

  // The four vertices of the outer circle on the axes (for the rigid-body constraints), and the wall
  // points' vertex dofs where owned.
  // A mesh from a file: the axis vertices of its point-symmetry constraints (if those hold its rigid-body
  // modes), its monitored points and the vertex whose u_z is held, as the file's checks found them.
  const bool axis_pins = !from_file_ || mesh_info_.point_symmetric;
  const double R = from_file_ ? mesh_info_.axis_radius : config_.mesh.outer_radius, a = config_.mesh.radius;
  const double tol = from_file_ ? 1e-7 * mesh_info_.size : 1e-9 * R;
  const Point<dim> axis_points[4] = {section_point<dim>(R, 0), section_point<dim>(-R, 0),
                                     section_point<dim>(0, R), section_point<dim>(0, -R)};
  std::vector<Point<dim>> point_at;
  if (from_file_)
    for (const auto &p : mesh_info_.points) {
      Point<dim> x;
      for (unsigned d = 0; d < dim; ++d) x[d] = p.at[d];
      point_at.push_back(x);
    }
  Point<dim> pin;
  for (unsigned d = 0; d < dim; ++d) pin[d] = mesh_info_.pin[d];
  const std::size_t n_points = from_file_ ? config_.file_mesh.points.size() : config_.wall_points.size();
  std::vector<types::global_dof_index> axis_dofs(12, 0);  // 1 + the dof, 0 where this rank does not see it
  types::global_dof_index pin_dof = 0;
  wall_dofs_.assign(n_points,
                    {numbers::invalid_dof_index, numbers::invalid_dof_index, numbers::invalid_dof_index});
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (cell->is_artificial()) continue;
    for (const auto v : cell->vertex_indices()) {
      const Point<dim> &p = cell->vertex(v);
      if (axis_pins)
        for (unsigned k = 0; k < 4; ++k)
          if (p.distance(axis_points[k]) < tol)
            for (unsigned c = 0; c < 3; ++c) axis_dofs[3 * k + c] = cell->vertex_dof_index(v, c) + 1;
      if (mesh_info_.pin_z && p.distance(pin) < tol) pin_dof = cell->vertex_dof_index(v, 2) + 1;
      for (std::size_t k = 0; k < n_points; ++k) {
        bool here = false;
        if (from_file_) {
          here = p.distance(point_at[k]) < tol;
        } else {
          const double angle = config_.wall_points[k].angle;
          here = p.distance(section_point<dim>(a * std::cos(angle), a * std::sin(angle))) < 1e-9 * a;
        }
        if (here && locally_owned_.is_element(cell->vertex_dof_index(v, 0)))
          wall_dofs_[k] = {cell->vertex_dof_index(v, 0), cell->vertex_dof_index(v, 1),
                           cell->vertex_dof_index(v, 2)};
      }
    }
  }
  if (axis_pins) {
    Utilities::MPI::max(ArrayView<const types::global_dof_index>(axis_dofs), comm_,
                        ArrayView<types::global_dof_index>(axis_dofs));
    for (auto &d : axis_dofs) {
      AssertThrow(d > 0, ExcMessage("fem: no vertex of the outer circle on an axis"));
      --d;
    }
    axis_dofs_ = axis_dofs;
    for (const auto d : axis_dofs_) locally_relevant_.add_index(d);
  }
  if (mesh_info_.pin_z) {
    pin_dof = Utilities::MPI::max(pin_dof, comm_);
    AssertThrow(pin_dof > 0, ExcMessage("fem: the vertex whose u_z is held is not on the mesh"));
    pin_dof_ = pin_dof - 1;
    locally_relevant_.add_index(pin_dof_);
  }
  for (std::size_t k = 0; k < wall_dofs_.size(); ++k) {
    const unsigned found =
        Utilities::MPI::sum(wall_dofs_[k][0] != numbers::invalid_dof_index ? 1u : 0u, comm_);
    const std::string name = from_file_ ? config_.file_mesh.points[k].name : config_.wall_points[k].name;
    AssertThrow(found == 1, ExcMessage("fem: wall point '" + name + "' is not on a mesh vertex of the wall"));
  }
  constraints_ = make_constraints();

  DynamicSparsityPattern dsp(locally_relevant_);
  DoFTools::make_sparsity_pattern(dof_handler_, dsp, constraints_, false);
  SparsityTools::distribute_sparsity_pattern(dsp, locally_owned_, comm_, locally_relevant_);
  system_matrix_.reinit(locally_owned_, locally_owned_, dsp, comm_);
  for (auto *v : {&system_rhs_, &newton_update_, &solution_, &trial_, &last_increment_})
    v->reinit(locally_owned_, comm_);
  trial_ghosted_.reinit(locally_owned_, locally_relevant_, comm_);
  solution_ghosted_.reinit(locally_owned_, locally_relevant_, comm_);

  // Quadrature-point history: the in-situ Kelvin strain, each point's radius and whether its cell is at
  // the wall.
  FEValues<dim> fv(mapping_, fe_, quadrature_, update_quadrature_points);
  const Strain kelvin = 1.5 / config_.material.primary_modulus * deviator(in_situ_);
  for (const auto &cell : triangulation_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    history_.initialize(cell, quadrature_.size());
    bool wall = false;
    for (const auto f : cell->face_indices())
      wall = wall || (cell->face(f)->at_boundary() && roles_.count(cell->face(f)->boundary_id()) &&
                      roles_.at(cell->face(f)->boundary_id()) == BoundaryRole::Excavation);
    fv.reinit(cell);
    const auto points = history_.get_data(cell);
    for (unsigned q = 0; q < points.size(); ++q) {
      points[q]->old_state.primary_strain = kelvin;
      points[q]->new_state = points[q]->old_state;
      points[q]->radius = std::hypot(fv.quadrature_point(q)[0], fv.quadrature_point(q)[1]);
      points[q]->wall_cell = wall;
    }
  }
}

// Rigid-body modes out without restraining the rock: the loads and the disc are symmetric under
// p -> -p, so is the displacement, and the constraints say just that at the four axis vertices of the
// outer circle (x and z translations: u(R, 0) = -u(-R, 0); y: u_y(0, R) = -u_y(0, -R)), plus no mean
// rotation: u_y(R, 0) - u_y(-R, 0) = u_x(0, R) - u_x(0, -R). They hold for the exact solution, so they
// carry no load.
// A mesh from a file: u = 0 on the fixed boundaries, u . n = 0 on the rollers, u_z = 0 at one vertex of a
// section held by rollers alone; or, with tractions only, the opening's point-symmetry constraints.
template <int dim>
AffineConstraints<double> OpeningProblem<dim>::make_constraints() const {
  AffineConstraints<double> c(locally_relevant_);
  const auto &d = axis_dofs_;  // 3 k + component of vertex k: (R, 0), (-R, 0), (0, R), (0, -R)
  auto opposite = [&](types::global_dof_index a, types::global_dof_index b) {
    c.add_line(a);
    c.add_entry(a, b, -1.0);
  };
  if (from_file_) {
    const auto &boundaries = config_.file_mesh.boundaries;
    for (std::size_t i = 0; i < boundaries.size(); ++i) {
      const BoundaryRole role = boundaries[i].second;
      if (role != BoundaryRole::Fixed && role != BoundaryRole::Roller) continue;
      ComponentMask mask(3, role == BoundaryRole::Fixed);
      if (role == BoundaryRole::Roller) mask.set(static_cast<unsigned>(mesh_info_.roller_axis[i]), true);
      const IndexSet held = DoFTools::extract_boundary_dofs(
          dof_handler_, mask, {static_cast<types::boundary_id>(boundaries[i].first)});
      for (const auto dof : held)
        if (!c.is_constrained(dof)) c.add_line(dof);
    }
    if (mesh_info_.pin_z && !c.is_constrained(pin_dof_)) c.add_line(pin_dof_);
    if (mesh_info_.point_symmetric) {
      opposite(d[0], d[3]);
      opposite(d[7], d[10]);
      opposite(d[2], d[5]);
      c.add_line(d[1]);
      c.add_entry(d[1], d[4], 1.0);
      c.add_entry(d[1], d[6], 1.0);
      c.add_entry(d[1], d[9], -1.0);
    }
    c.close();
    return c;
  }
  opposite(d[0], d[3]);
  opposite(d[7], d[10]);
  if constexpr (dim == 2) {
    opposite(d[2], d[5]);
  } else {
    // A slice: u_z = 0 on both faces (plane strain), which also holds the z translation.
    const FEValuesExtractors::Scalar uz(2);
    const IndexSet faces = DoFTools::extract_boundary_dofs(dof_handler_, fe_.component_mask(uz), {3, 4});
    for (const auto dof : faces)
      if (!c.is_constrained(dof)) c.add_line(dof);
  }
  c.add_line(d[1]);
  c.add_entry(d[1], d[4], 1.0);
  c.add_entry(d[1], d[6], 1.0);
  c.add_entry(d[1], d[9], -1.0);
  c.close();
  return c;
}

// The AMG's near-null space: translations in x, y, z and the rotation about z (the other two rotations
// strain a section whose d/dz is zero; a 3D mesh from a file has them too), orthonormalised.
template <int dim>
void OpeningProblem<dim>::setup_linear_solver() {
  std::map<types::global_dof_index, Point<dim>> points;
  DoFTools::map_dofs_to_support_points(mapping_, dof_handler_, points);
  std::vector<unsigned> component(locally_owned_.n_elements(), 0);
  std::vector<types::global_dof_index> dofs(fe_.n_dofs_per_cell());
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    cell->get_dof_indices(dofs);
    for (unsigned i = 0; i < dofs.size(); ++i)
      if (locally_owned_.is_element(dofs[i]))
        component[locally_owned_.index_within_set(dofs[i])] = fe_.system_to_component_index(i).first;
  }
  bool interleaved = locally_owned_.n_elements() % 3 == 0;
  for (std::size_t k = 0; interleaved && k < component.size(); ++k) interleaved = component[k] == k % 3;
  interleaved = Utilities::MPI::min(interleaved ? 1 : 0, comm_) == 1;

  const unsigned n_modes = from_file_ && dim == 3 ? 6 : 4;
  Vec modes[6];
  const auto n_local = static_cast<PetscInt>(locally_owned_.n_elements());
  for (unsigned m = 0; m < n_modes; ++m) VecCreateMPI(comm_, n_local, PETSC_DETERMINE, &modes[m]);
  PetscScalar *v[6];
  for (unsigned m = 0; m < n_modes; ++m) VecGetArray(modes[m], &v[m]);
  std::size_t k = 0;
  for (const auto dof : locally_owned_) {
    const Point<dim> &p = points.at(dof);
    const unsigned c = component[k];
    for (unsigned m = 0; m < 3; ++m) v[m][k] = c == m ? 1.0 : 0.0;
    v[3][k] = c == 0 ? -p[1] : c == 1 ? p[0] : 0.0;
    if (n_modes == 6) {
      const double z = p[dim - 1];
      v[4][k] = c == 1 ? -z : c == 2 ? p[1] : 0.0;  // about x
      v[5][k] = c == 0 ? z : c == 2 ? -p[0] : 0.0;  // about y
    }
    ++k;
  }
  for (unsigned m = 0; m < n_modes; ++m) VecRestoreArray(modes[m], &v[m]);
  for (unsigned m = 0; m < n_modes; ++m) {  // Gram-Schmidt
    for (unsigned l = 0; l < m; ++l) {
      PetscScalar dot;
      VecDot(modes[m], modes[l], &dot);
      VecAXPY(modes[m], -dot, modes[l]);
    }
    VecNormalize(modes[m], nullptr);
  }
  MatNullSpace space;
  MatNullSpaceCreate(comm_, PETSC_FALSE, static_cast<PetscInt>(n_modes), modes, &space);
  krylov_.create(system_matrix_, interleaved ? space : nullptr, 3);
  MatNullSpaceDestroy(&space);
  for (unsigned m = 0; m < n_modes; ++m) VecDestroy(&modes[m]);
  if (!interleaved) observer_.on_message("fem: dofs not node-interleaved: AMG without rigid-body modes");
}

template class OpeningProblem<2>;
template class OpeningProblem<3>;

}  // namespace rockcreep::fem
