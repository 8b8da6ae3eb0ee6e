// Cylinder problem, part 2: the global residual and tangent (step-44 style assembly). At every
// quadrature point the law advances from the accepted state to the current strain iterate and returns
// stress and consistent tangent; the trial state is kept until the step is accepted.
#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

#include "fem/cell_tangent.h"
#include "fem/cylinder_problem.h"

namespace rockcreep::fem {

using namespace dealii;

namespace {
// Penalty stiffness of a sticking end face point, in Young's moduli per axial cell extent: its spring
// adds a compliance of 1/kPlatenPenalty of the cell's own (stiffer springs make Newton cycle between
// stick and slip).
constexpr double kPlatenPenalty = 10;

// Receives stretch k of `in` ([from_start[k], from_start[k + 1]) x width values) from rank from[k] and
// sends stretch k of `out` to rank to[k], then waits for all of it.
template <typename T>
void exchange_stretches(MPI_Comm comm, int tag, MPI_Datatype type, int width, const std::vector<int> &to,
                        const std::vector<PetscInt> &to_start, const T *out, const std::vector<int> &from,
                        const std::vector<PetscInt> &from_start, T *in) {
  std::vector<MPI_Request> requests;
  for (std::size_t k = 0; k < from.size(); ++k)
    MPI_Irecv(in + width * from_start[k], static_cast<int>(width * (from_start[k + 1] - from_start[k])), type,
              from[k], tag, comm, &requests.emplace_back());
  for (std::size_t k = 0; k < to.size(); ++k)
    MPI_Isend(out + width * to_start[k], static_cast<int>(width * (to_start[k + 1] - to_start[k])), type,
              to[k], tag, comm, &requests.emplace_back());
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
}
}  // namespace

void CylinderProblem::add_platen_friction(const typename DoFHandler<3>::active_cell_iterator &cell,
                                          const FEValues<3> &fe_values, FEFaceValues<3> &face_values,
                                          bool update, double pressure, Vector<double> *cell_rhs,
                                          FullMatrix<double> *matrix, int &slipping) {
  const long offset = platen_offset_[cell->active_cell_index()];
  if (offset < 0) return;
  // d(pressure)/d(dof j) = -(1/V) sum_q JxW (C : sym_grad N_j)_xx = -(1/V) sum_q JxW C[0][0][c_j][n] g_j[n].
  std::vector<double> pressure_gradient;
  if (matrix) {
    const auto history = quadrature_point_history_.get_data(cell);
    pressure_gradient.assign(fe_.n_dofs_per_cell(), 0);
    double volume = 0;
    for (unsigned q = 0; q < quadrature_.size(); ++q) {
      const Tangent &C = history[q]->tangent;
      const double JxW = fe_values.JxW(q);
      volume += JxW;
      for (unsigned j = 0; j < fe_.n_dofs_per_cell(); ++j) {
        const unsigned c = fe_.system_to_component_index(j).first;
        const Tensor<1, 3> g = fe_values.shape_grad(j, q);
        pressure_gradient[j] -= JxW * (C[0][0][c][0] * g[0] + C[0][0][c][1] * g[1] + C[0][0][c][2] * g[2]);
      }
    }
    for (double &x : pressure_gradient) x /= volume;
  }
  const double k = kPlatenPenalty * config_.material.youngs_modulus / cell->extent_in_direction(0);
  const double limit = config_.mesh.platen_friction * std::max(pressure, 0.0);  // Pa
  const FEValuesExtractors::Vector displacement(0);
  const unsigned n = fe_.n_dofs_per_cell(), n_q = face_quadrature_.size();
  std::vector<Tensor<1, 3>> u(n_q);
  PlatenPoint *point = &platen_points_[offset];
  for (const auto f : cell->face_indices()) {
    if (!cell->face(f)->at_boundary() || cell->face(f)->boundary_id() == 0) continue;
    face_values.reinit(cell, f);
    if (update) face_values[displacement].get_function_values(trial_ghosted_, u);
    for (unsigned q = 0; q < n_q; ++q, ++point) {
      std::array<double, 2> t{0, 0};  // shear traction on the rock, Pa
      if (update) {
        const std::array<double, 2> trial{-k * (u[q][1] - point->slip_old[0]),
                                          -k * (u[q][2] - point->slip_old[1])};
        const double size = std::hypot(trial[0], trial[1]);
        if (size <= limit) {
          t = trial;
          point->slip_new = point->slip_old;
          point->stiffness = {k, 0, k};
          point->per_pressure = {0, 0};
        } else {
          const double r = limit / size, d0 = trial[0] / size, d1 = trial[1] / size;
          t = {r * trial[0], r * trial[1]};
          point->slip_new = {u[q][1] + t[0] / k, u[q][2] + t[1] / k};
          point->stiffness = {k * r * (1 - d0 * d0), -k * r * d0 * d1, k * r * (1 - d1 * d1)};
          const double mu = pressure > 0 ? config_.mesh.platen_friction : 0;
          point->per_pressure = {mu * d0, mu * d1};
          ++slipping;
        }
      }
      const double JxW = face_values.JxW(q);
      const std::array<double, 3> &K = point->stiffness;
      for (unsigned i = 0; i < n; ++i) {
        const unsigned ci = fe_.system_to_component_index(i).first;
        if (ci == 0) continue;
        const double Ni = face_values.shape_value(i, q);
        if (cell_rhs) (*cell_rhs)(i) += Ni * t[ci - 1] * JxW;
        if (!matrix) continue;
        const double dp = point->per_pressure[ci - 1];
        for (unsigned j = 0; j < n; ++j) {
          const unsigned cj = fe_.system_to_component_index(j).first;
          // K = -d(rhs)/du: the spring through the face values, the limit through the pressure.
          double kij = -dp * pressure_gradient[j];
          if (cj != 0) kij += (ci == cj ? K[ci == 1 ? 0 : 2] : K[1]) * face_values.shape_value(j, q);
          (*matrix)(i, j) += Ni * kij * JxW;
        }
      }
    }
  }
}

// Residual (and, with `with_matrix`, the tangent) at the current iterate trial_ghosted_. At every
// quadrature point the law advances from the accepted state; its stress, tangent and trial state are
// kept in the point's history, so assemble_tangent() can build the matrix later without calling the
// law again.
AssemblyStats CylinderProblem::assemble_system(const Loads &loads, double dt,
                                               const AffineConstraints<double> &constraints,
                                               bool with_matrix) {
  if (with_matrix) system_matrix_ = 0;
  system_rhs_ = 0;
  AssemblyStats stats;

  FEValues<3> fe_values(mapping_, fe_, quadrature_, update_gradients | update_JxW_values);
  FEFaceValues<3> fe_face_values(mapping_, fe_, face_quadrature_,
                                 update_values | update_normal_vectors | update_JxW_values);
  const FEValuesExtractors::Vector displacement(0);
  const unsigned dofs_per_cell = fe_.n_dofs_per_cell(), n_q = quadrature_.size();
  FullMatrix<double> cell_matrix(dofs_per_cell, dofs_per_cell);
  Vector<double> cell_rhs(dofs_per_cell), cell_internal(dofs_per_cell);
  std::vector<types::global_dof_index> dof_indices(dofs_per_cell);
  std::vector<SymmetricTensor<2, 3>> strain(n_q);
  FEFaceValues<3> platen_face_values(mapping_, fe_, face_quadrature_, update_values | update_JxW_values);
  const double threshold = config_.damage_threshold;
  std::vector<unsigned> component(dofs_per_cell);
  for (unsigned i = 0; i < dofs_per_cell; ++i) component[i] = fe_.system_to_component_index(i).first;
  detail::CellTangent<3> cell_tangent(fe_);
  double force_scale_sq = 0;

  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    cell_rhs = 0;
    cell_internal = 0;
    fe_values[displacement].get_function_symmetric_gradients(trial_ghosted_, strain);
    const auto history = quadrature_point_history_.get_data(cell);
    double cell_sigma_xx = 0, cell_volume = 0;

    for (unsigned q = 0; q < n_q; ++q) {
      QuadraturePointData &point = *history[q];
      const LawUpdate up =
          law_.update(point.old_state, strain[q], dt, point.flow_rate * dt, point.drive_offset);
      if (dt > 0) point.flow_rate = up.viscoplastic_increment / dt;
      point.new_state = up.state;
      point.stress = up.stress;
      point.tangent = up.tangent;
      point.symmetric = up.symmetric;
      point.equivalent_stress = up.equivalent_stress;
      stats.law_converged = stats.law_converged && up.converged;
      stats.symmetric = stats.symmetric && up.symmetric;
      // A point that had already reached critical damage is a crack: it carries little stress and its
      // flow, however fast, is not what the step size should resolve.
      if (point.old_state.damage < law_.material().critical_damage) {
        stats.max_inelastic_increment =
            std::max(stats.max_inelastic_increment, up.viscoplastic_increment + up.primary_increment);
        stats.max_damage_increment = std::max(stats.max_damage_increment, up.damage_increment);
      }
      stats.max_damage = std::max(stats.max_damage, up.state.damage);

      const double JxW = fe_values.JxW(q);
      if (up.state.damage >= threshold) {
        stats.damaged_volume += JxW;
        stats.damaged_depth = std::max(stats.damaged_depth, point.wall_distance);
      }
      if (up.viscoplastic_increment > 0) {
        stats.yielded_volume += JxW;
        stats.yielded_depth = std::max(stats.yielded_depth, point.wall_distance);
      }
      if (point.surface_cell) stats.max_surface_damage = std::max(stats.max_surface_damage, up.state.damage);
      cell_sigma_xx += up.stress[0][0] * JxW;
      cell_volume += JxW;
      stats.integral_sigma_xx += up.stress[0][0] * JxW;
      stats.integral_damage += up.state.damage * JxW;
      stats.volume += JxW;

      for (unsigned i = 0; i < dofs_per_cell; ++i) {  // sym_grad(N_i) : sigma
        const Tensor<1, 3> g = fe_values.shape_grad(i, q);
        const unsigned ci = component[i];
        cell_internal(i) +=
            (up.stress[ci][0] * g[0] + up.stress[ci][1] * g[1] + up.stress[ci][2] * g[2]) * JxW;
      }
    }
    if (with_matrix) cell_tangent.compute(fe_values, history, cell_matrix);
    force_scale_sq += cell_internal.norm_sqr();
    cell_rhs -= cell_internal;
    if (frictional_ends())
      add_platen_friction(cell, fe_values, platen_face_values, true, -cell_sigma_xx / cell_volume, &cell_rhs,
                          with_matrix ? &cell_matrix : nullptr, stats.slipping_points);

    // Dead loads: confining pressure on the hull, axial stress on end 2 (compression positive).
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      const auto id = cell->face(f)->boundary_id();
      double pressure = 0;
      if (id == 0)
        pressure = loads.sigma3;
      else if (id == 2 && !loads.strain_control && !tied_platen(loads))
        pressure = loads.sigma1;
      if (pressure == 0) continue;
      fe_face_values.reinit(cell, f);
      for (unsigned q = 0; q < face_quadrature_.size(); ++q) {
        const Tensor<1, 3> traction = -pressure * fe_face_values.normal_vector(q);
        for (unsigned i = 0; i < dofs_per_cell; ++i)
          cell_rhs(i) += traction * fe_face_values[displacement].value(i, q) * fe_face_values.JxW(q);
      }
    }

    cell->get_dof_indices(dof_indices);
    if (with_matrix)
      constraints.distribute_local_to_global(cell_matrix, cell_rhs, dof_indices, system_matrix_, system_rhs_);
    else
      constraints.distribute_local_to_global(cell_rhs, dof_indices, system_rhs_);
  }
  // Rigid platen under stress control: the axial force on end 2 acts on its master dof.
  if (tied_platen(loads) && locally_owned_.is_element(platen_master_))
    system_rhs_(platen_master_) += -loads.sigma1 * end2_area_;
  if (with_matrix) system_matrix_.compress(VectorOperation::add);
  system_rhs_.compress(VectorOperation::add);

  // Global reductions of the statistics: one for the sums, one for the maxima (the flags as maxima of
  // their negation), as every reduction is a synchronisation of the ranks.
  {
    double sums[8] = {force_scale_sq,
                      stats.integral_sigma_xx,
                      stats.integral_damage,
                      stats.volume,
                      stats.damaged_volume,
                      stats.yielded_volume,
                      static_cast<double>(stats.slipping_points),
                      0};
    double maxima[8] = {stats.max_inelastic_increment,
                        stats.max_damage_increment,
                        stats.max_damage,
                        stats.damaged_depth,
                        stats.yielded_depth,
                        stats.max_surface_damage,
                        stats.law_converged ? 0.0 : 1.0,
                        stats.symmetric ? 0.0 : 1.0};
    Utilities::MPI::sum(ArrayView<const double>(sums, 8), comm_, ArrayView<double>(sums, 8));
    Utilities::MPI::max(ArrayView<const double>(maxima, 8), comm_, ArrayView<double>(maxima, 8));
    stats.internal_force_scale = std::sqrt(sums[0]);
    stats.integral_sigma_xx = sums[1], stats.integral_damage = sums[2], stats.volume = sums[3];
    stats.damaged_volume = sums[4], stats.yielded_volume = sums[5];
    stats.slipping_points = static_cast<int>(sums[6]);
    stats.max_inelastic_increment = maxima[0], stats.max_damage_increment = maxima[1];
    stats.max_damage = maxima[2], stats.damaged_depth = maxima[3], stats.yielded_depth = maxima[4];
    stats.max_surface_damage = maxima[5];
    stats.law_converged = maxima[6] == 0;
    stats.symmetric = maxima[7] == 0;
  }
  // Slipping points make the AMG preconditioner of the (symmetric) tangent indefinite at times, which CG
  // cannot take: GMRES solves those systems.
  if (stats.slipping_points > 0) stats.symmetric = false;
  return stats;
}

// The positions of every cell-matrix entry in the local CSR arrays of system_matrix_ (its sparsity
// pattern holds every coupling of a cell, so every entry of an owned row has one).
void CylinderProblem::setup_tangent_layout() {
  TangentLayout &layout = tangent_layout_;
  Mat A = system_matrix_;
  PetscBool mpi = PETSC_FALSE;
  PetscObjectTypeCompare(reinterpret_cast<PetscObject>(A), MATMPIAIJ, &mpi);
  const PetscInt *off_columns = nullptr;  // global column of each off-diagonal block column (sorted)
  if (mpi)
    MatMPIAIJGetSeqAIJ(A, &layout.diagonal, &layout.off_diagonal, &off_columns);
  else
    layout.diagonal = A;
  AssertThrow(locally_owned_.is_contiguous(), ExcMessage("fem: owned dofs not contiguous"));
  layout.first_row = locally_owned_.n_elements() ? *locally_owned_.begin() : 0;
  layout.end_row = layout.first_row + locally_owned_.n_elements();

  PetscInt n_rows = 0, n_off = 0;
  const PetscInt *d_ia, *d_ja, *o_ia = nullptr, *o_ja = nullptr;
  PetscBool done;
  MatGetRowIJ(layout.diagonal, 0, PETSC_FALSE, PETSC_FALSE, &n_rows, &d_ia, &d_ja, &done);
  AssertThrow(done, ExcMessage("fem: no CSR access to the tangent"));
  if (layout.off_diagonal) {
    MatGetRowIJ(layout.off_diagonal, 0, PETSC_FALSE, PETSC_FALSE, &n_rows, &o_ia, &o_ja, &done);
    AssertThrow(done, ExcMessage("fem: no CSR access to the tangent"));
    MatGetSize(layout.off_diagonal, nullptr, &n_off);
  }
  // The index of `column` in row `row` of a block's CSR arrays (columns sorted within a row).
  auto find = [](const PetscInt *ia, const PetscInt *ja, PetscInt row, PetscInt column) {
    const PetscInt *p = std::lower_bound(ja + ia[row], ja + ia[row + 1], column);
    AssertThrow(p != ja + ia[row + 1] && *p == column, ExcMessage("fem: entry outside the sparsity pattern"));
    return static_cast<PetscInt>(p - ja);
  };

  // The encoded position (TangentLayout::position) of global column `column` in local row `row`.
  auto owned_position = [&](PetscInt row, PetscInt column) {
    if (column >= static_cast<PetscInt>(layout.first_row) && column < static_cast<PetscInt>(layout.end_row))
      return find(d_ia, d_ja, row, column - static_cast<PetscInt>(layout.first_row));
    const PetscInt *c = std::lower_bound(off_columns, off_columns + n_off, column);
    return -1 - find(o_ia, o_ja, row, static_cast<PetscInt>(c - off_columns));
  };

  const unsigned n = fe_.n_dofs_per_cell();
  std::vector<types::global_dof_index> dofs(n);
  // The rows owned elsewhere and their columns: every (row, column) pair of the owned cells, sorted.
  std::vector<std::pair<PetscInt, PetscInt>> ghost_entries;
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    cell->get_dof_indices(dofs);
    for (unsigned i = 0; i < n; ++i)
      if (dofs[i] < layout.first_row || dofs[i] >= layout.end_row)
        for (unsigned j = 0; j < n; ++j)
          ghost_entries.emplace_back(static_cast<PetscInt>(dofs[i]), static_cast<PetscInt>(dofs[j]));
  }
  std::sort(ghost_entries.begin(), ghost_entries.end());
  ghost_entries.erase(std::unique(ghost_entries.begin(), ghost_entries.end()), ghost_entries.end());
  layout.ghost_values.assign(ghost_entries.size(), 0.0);
  exchange_ghost_pattern(ghost_entries, [&](PetscInt row, PetscInt column) {
    return owned_position(row - static_cast<PetscInt>(layout.first_row), column);
  });
  auto ghost_position = [&](PetscInt row, PetscInt column) {
    const auto at = std::lower_bound(ghost_entries.begin(), ghost_entries.end(), std::make_pair(row, column));
    return static_cast<PetscInt>(at - ghost_entries.begin());
  };

  layout.position.clear();
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    cell->get_dof_indices(dofs);
    for (unsigned i = 0; i < n; ++i) {
      const bool owned = dofs[i] >= layout.first_row && dofs[i] < layout.end_row;
      const auto row = static_cast<PetscInt>(dofs[i] - layout.first_row);
      for (unsigned j = 0; j < n; ++j) {
        if (!owned) {
          layout.position.push_back(
              ghost_position(static_cast<PetscInt>(dofs[i]), static_cast<PetscInt>(dofs[j])));
        } else {
          layout.position.push_back(owned_position(row, static_cast<PetscInt>(dofs[j])));
        }
      }
    }
  }
  MatRestoreRowIJ(layout.diagonal, 0, PETSC_FALSE, PETSC_FALSE, &n_rows, &d_ia, &d_ja, &done);
  if (layout.off_diagonal)
    MatRestoreRowIJ(layout.off_diagonal, 0, PETSC_FALSE, PETSC_FALSE, &n_rows, &o_ia, &o_ja, &done);
  layout.ready = true;
}

// The exchange of ghost-row entries (TangentLayout): who sends what to whom, and where the owner adds
// each received value. `entries` are the (row, column) pairs of ghost_values, in its order.
void CylinderProblem::exchange_ghost_pattern(
    const std::vector<std::pair<PetscInt, PetscInt>> &entries,
    const std::function<PetscInt(PetscInt, PetscInt)> &owned_position) {
  TangentLayout &layout = tangent_layout_;
  const int ranks = Utilities::MPI::n_mpi_processes(comm_);
  // Every rank's owned rows [first, end) (contiguous, ascending with the rank; empty on some ranks).
  const auto ends = Utilities::MPI::all_gather(
      comm_, std::make_pair(static_cast<PetscInt>(layout.first_row), static_cast<PetscInt>(layout.end_row)));
  auto owner = [&](PetscInt row) {
    for (int r = 0; r < ranks; ++r)
      if (row >= ends[r].first && row < ends[r].second) return r;
    AssertThrow(false, ExcMessage("fem: a dof that no rank owns"));
    return -1;
  };
  std::vector<int> send_count(ranks, 0), receive_count(ranks, 0);
  int last = -1;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    // Rows ascend: the owner changes only where the row passes the last owner's end.
    if (last < 0 || entries[k].first >= ends[last].second) last = owner(entries[k].first);
    ++send_count[last];
  }
  MPI_Alltoall(send_count.data(), 1, MPI_INT, receive_count.data(), 1, MPI_INT, comm_);
  layout.send_rank.clear(), layout.send_start = {0};
  layout.receive_rank.clear(), layout.receive_start = {0};
  for (int r = 0; r < ranks; ++r) {
    if (send_count[r] > 0)
      layout.send_rank.push_back(r), layout.send_start.push_back(layout.send_start.back() + send_count[r]);
    if (receive_count[r] > 0)
      layout.receive_rank.push_back(r),
          layout.receive_start.push_back(layout.receive_start.back() + receive_count[r]);
  }
  // The (row, column) pairs once, as 2 PetscInts each.
  std::vector<PetscInt> sent(2 * entries.size()),
      got(2 * static_cast<std::size_t>(layout.receive_start.back()));
  for (std::size_t k = 0; k < entries.size(); ++k)
    sent[2 * k] = entries[k].first, sent[2 * k + 1] = entries[k].second;
  exchange_stretches(comm_, 0, Utilities::MPI::mpi_type_id_for_type<PetscInt>, 2, layout.send_rank,
                     layout.send_start, sent.data(), layout.receive_rank, layout.receive_start, got.data());
  layout.receive_position.resize(got.size() / 2);
  for (std::size_t k = 0; k < layout.receive_position.size(); ++k)
    layout.receive_position[k] = owned_position(got[2 * k], got[2 * k + 1]);
  layout.received.assign(layout.receive_position.size(), 0.0);
}

// Adds what the other ranks' owned cells give the owned rows (TangentLayout) into the local blocks.
void CylinderProblem::exchange_ghost_values(PetscScalar *diagonal_values, PetscScalar *off_values) {
  TangentLayout &layout = tangent_layout_;
  exchange_stretches(comm_, 1, MPIU_SCALAR, 1, layout.send_rank, layout.send_start,
                     layout.ghost_values.data(), layout.receive_rank, layout.receive_start,
                     layout.received.data());
  for (std::size_t k = 0; k < layout.received.size(); ++k) {
    const PetscInt p = layout.receive_position[k];
    if (p >= 0)
      diagonal_values[p] += layout.received[k];
    else
      off_values[-1 - p] += layout.received[k];
  }
}

// The tangent matrix from the tangents the last assemble_system() stored at the quadrature points
// (homogeneous constraints: the right-hand side is not touched). Owned rows are added straight into the
// matrix's value arrays at the positions of tangent_layout_; rows owned by another rank are summed over
// the owned cells in the layout's ghost rows and sent to their owner (exchange_ghost_values). As
// AffineConstraints::distribute_local_to_global does, the row and column of a constrained dof are left out
// and its diagonal gets |K_ii| of every cell that holds it (positive: the tangent's diagonal keeps at least 1
// - critical_damage of the elastic one).
void CylinderProblem::assemble_tangent(const AffineConstraints<double> &constraints, bool tied) {
  // Tied end-2 dofs pass their rows and columns on to the master: AffineConstraints condenses them, not
  // the layout.
  if (!tied && !tangent_layout_.ready) setup_tangent_layout();
  const TangentLayout &layout = tangent_layout_;
  system_matrix_ = 0;
  PetscScalar *diagonal_values = nullptr, *off_values = nullptr;
  std::fill(tangent_layout_.ghost_values.begin(), tangent_layout_.ghost_values.end(), 0.0);
  PetscScalar *ghost_values = tangent_layout_.ghost_values.data();
  if (!tied) {
    MatSeqAIJGetArray(layout.diagonal, &diagonal_values);
    if (layout.off_diagonal) MatSeqAIJGetArray(layout.off_diagonal, &off_values);
  }

  FEValues<3> fe_values(mapping_, fe_, quadrature_, update_gradients | update_JxW_values);
  FEFaceValues<3> face_values(mapping_, fe_, face_quadrature_, update_values | update_JxW_values);
  int slipping = 0;
  const unsigned n = fe_.n_dofs_per_cell();
  FullMatrix<double> cell_matrix(n, n);
  std::vector<types::global_dof_index> dof_indices(n);
  std::vector<bool> constrained(n);
  detail::CellTangent<3> cell_tangent(fe_);
  const PetscInt *position = layout.position.data();
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    cell_tangent.compute(fe_values, quadrature_point_history_.get_data(cell), cell_matrix);
    if (frictional_ends())
      add_platen_friction(cell, fe_values, face_values, false, 0, nullptr, &cell_matrix, slipping);
    cell->get_dof_indices(dof_indices);
    if (tied) {
      constraints.distribute_local_to_global(cell_matrix, dof_indices, system_matrix_);
      continue;
    }
    for (unsigned i = 0; i < n; ++i) constrained[i] = constraints.is_constrained(dof_indices[i]);
    for (unsigned i = 0; i < n; ++i, position += n) {
      const bool owned = dof_indices[i] >= layout.first_row && dof_indices[i] < layout.end_row;
      if (owned) {
        if (constrained[i]) {
          diagonal_values[position[i]] += std::abs(cell_matrix(i, i));
          continue;
        }
        for (unsigned j = 0; j < n; ++j) {
          if (constrained[j]) continue;
          const PetscInt p = position[j];
          if (p >= 0)
            diagonal_values[p] += cell_matrix(i, j);
          else
            off_values[-1 - p] += cell_matrix(i, j);
        }
      } else if (constrained[i]) {
        ghost_values[position[i]] += std::abs(cell_matrix(i, i));
      } else {
        for (unsigned j = 0; j < n; ++j)
          if (!constrained[j]) ghost_values[position[j]] += cell_matrix(i, j);
      }
    }
  }
  if (!tied) {
    exchange_ghost_values(diagonal_values, off_values);
    MatSeqAIJRestoreArray(layout.diagonal, &diagonal_values);
    if (layout.off_diagonal) MatSeqAIJRestoreArray(layout.off_diagonal, &off_values);
  }
  system_matrix_.compress(VectorOperation::add);
}

// The trial state of every point becomes its accepted state; the step's increment and the one before are
// kept for the predictor of the next step.
void CylinderProblem::accept_step(double dt) {
  previous_increment_.swap(last_increment_);
  previous_dt_ = last_dt_;
  last_increment_ = trial_;
  last_increment_ -= solution_;
  last_dt_ = dt;
  predictor_increments_ = dt > 0 ? std::min(predictor_increments_ + 1, 2u) : 0;
  solution_ = trial_;
  solution_ghosted_ = solution_;
  for (const auto &cell : triangulation_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    for (auto &point : quadrature_point_history_.get_data(cell)) point->old_state = point->new_state;
  }
  for (auto &point : platen_points_) point.slip_old = point.slip_new;
  if (nonlocal_) update_drive_offsets();
}

// Nonlocal damage drive (fem/LAW.md §2a): smooths the equivalent stress of the accepted state and keeps
// s_bar - s at every point. The next step's drive is s + (s_bar - s) with its own s: the offset lags by one
// step, but a uniform field gets offset 0 and so exactly the local law.
void CylinderProblem::update_drive_offsets() {
  std::vector<double> s;
  s.reserve(triangulation_.n_locally_owned_active_cells() * quadrature_.size());
  for (const auto &cell : triangulation_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    for (const auto &point : quadrature_point_history_.get_data(cell)) s.push_back(point->equivalent_stress);
  }
  const std::vector<double> s_bar = nonlocal_->smooth(s);
  std::size_t k = 0;
  for (const auto &cell : triangulation_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    for (auto &point : quadrature_point_history_.get_data(cell)) {
      point->drive_offset = s_bar[k] - s[k];
      ++k;
    }
  }
}

}  // namespace rockcreep::fem
