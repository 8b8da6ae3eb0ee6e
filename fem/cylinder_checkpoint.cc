// Cylinder problem, part 6: checkpoints (fem/checkpoint.h). Each rank encodes its own state; rank 0
// gathers the parts and adds the time loop's state; on resume rank 0 scatters them again.
#include <deal.II/base/mpi.h>

#include <boost/archive/binary_iarchive.hpp>
#include <boost/archive/binary_oarchive.hpp>
#include <boost/serialization/vector.hpp>

#include <sstream>

#include "fem/checkpoint.h"
#include "fem/checkpoint_codec.h"
#include "fem/cylinder_problem.h"

namespace rockcreep::fem {

using namespace dealii;
using detail::Reader;
using detail::Writer;

namespace {

static_assert(sizeof(Strain) == 6 * sizeof(double), "a Strain is written as its six entries");

template <class IO, class S>
void law_state_fields(IO &io, S &s) {
  io(s.viscoplastic_strain), io(s.primary_strain), io(s.damage), io(s.accumulated_viscoplastic_strain);
  io(s.viscoplastic_rate), io(s.primary_rate), io(s.multiplier_rate), io(s.damage_drive);
}

// The owned entries of a distributed vector.
std::vector<double> owned_values(const PETScWrappers::MPI::Vector &v) {
  std::vector<double> out(v.locally_owned_size());
  const auto range = v.local_range();
  for (auto i = range.first; i < range.second; ++i) out[i - range.first] = v(i);
  return out;
}

void set_owned_values(PETScWrappers::MPI::Vector &v, const std::vector<double> &values) {
  if (values.size() != v.locally_owned_size())
    throw CheckpointError("corrupt: a vector of " + std::to_string(values.size()) +
                          " entries, the mesh has " + std::to_string(v.locally_owned_size()) +
                          " on this rank");
  const auto range = v.local_range();
  for (auto i = range.first; i < range.second; ++i) v(i) = values[i - range.first];
  v.compress(VectorOperation::insert);
}

template <class IO, class T>
void loop_fields(IO &io, T &L) {
  io(L.step), io(L.t), io(L.dt), io(L.m), io(L.loads), io(L.result), io(L.work), io(L.stage), io(L.t0);
  io(L.platen0), io(L.stage_start), io(L.lateral0), io(L.outcomes), io(L.last_rate), io(L.last_middle);
}
static_assert(std::is_trivially_copyable_v<Measurements> && std::is_trivially_copyable_v<Loads> &&
              std::is_trivially_copyable_v<Result> && std::is_trivially_copyable_v<WorkCounters> &&
              std::is_trivially_copyable_v<protocol::StepOutcome> &&
              std::is_trivially_copyable_v<protocol::SpecimenState> &&
              std::is_trivially_copyable_v<HistorySample>);

}  // namespace

std::string CylinderProblem::save_rank_state() const {
  Writer w;
  w(static_cast<std::uint64_t>(dof_handler_.n_dofs()));
  w(owned_values(solution_)), w(owned_values(last_increment_)), w(owned_values(previous_increment_));
  w(last_dt_), w(previous_dt_), w(predictor_increments_);
  std::uint64_t points = 0;
  for (const auto &cell : triangulation_.active_cell_iterators())
    if (cell->is_locally_owned()) points += quadrature_.size();
  w(points);
  for (const auto &cell : triangulation_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    for (const auto &p : quadrature_point_history_.get_data(cell)) {
      law_state_fields(w, p->old_state);
      w(p->stress), w(p->equivalent_stress), w(p->flow_rate), w(p->drive_offset);
    }
  }
  w(static_cast<std::uint64_t>(platen_points_.size()));
  for (const auto &p : platen_points_) w(p.slip_old);
  w(nonlocal_ ? owned_values(nonlocal_->field()) : std::vector<double>());
  return std::move(w.out);
}

void CylinderProblem::restore_rank_state(const std::string &bytes) {
  Reader r(bytes.data(), bytes.size());
  std::uint64_t n_dofs = 0;
  r(n_dofs);
  if (n_dofs != dof_handler_.n_dofs())
    throw CheckpointError("written for a mesh of " + std::to_string(n_dofs) + " unknowns, this one has " +
                          std::to_string(dof_handler_.n_dofs()));
  std::vector<double> v;
  r(v), set_owned_values(solution_, v);
  r(v), set_owned_values(last_increment_, v);
  r(v), set_owned_values(previous_increment_, v);
  solution_ghosted_ = solution_;
  r(last_dt_), r(previous_dt_), r(predictor_increments_);
  std::uint64_t points = 0, expected = 0;
  r(points);
  for (const auto &cell : triangulation_.active_cell_iterators())
    if (cell->is_locally_owned()) expected += quadrature_.size();
  if (points != expected) throw CheckpointError("corrupt: the quadrature points do not match the mesh");
  for (const auto &cell : triangulation_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    for (auto &p : quadrature_point_history_.get_data(cell)) {
      law_state_fields(r, p->old_state);
      p->new_state = p->old_state;
      r(p->stress), r(p->equivalent_stress), r(p->flow_rate), r(p->drive_offset);
    }
  }
  std::uint64_t n_platen = 0;
  r(n_platen);
  if (n_platen != platen_points_.size()) throw CheckpointError("corrupt: the end face points do not match");
  for (auto &p : platen_points_) r(p.slip_old), p.slip_new = p.slip_old;
  r(v);
  if (nonlocal_) set_owned_values(nonlocal_->field(), v);
  if (!r.at_end()) throw CheckpointError("corrupt: trailing bytes after a rank's state");
}

std::string CylinderProblem::save_checkpoint(const LoopState &loop) const {
  const std::vector<std::string> parts = Utilities::MPI::gather(comm_, save_rank_state(), 0);
  if (Utilities::MPI::this_mpi_process(comm_) != 0) return {};
  Writer shared;
  loop_fields(shared, loop);
  shared(samples_);
  shared(output_index_);
  std::ostringstream xdmf;
  {
    boost::archive::binary_oarchive archive(xdmf);
    archive << xdmf_entries_;
  }
  shared(xdmf.str());
  Writer body;
  body(shared.out);
  for (const auto &p : parts) body(p);
  return detail::frame_checkpoint(config_fingerprint(config_), 0, parts.size(), body.out);
}

void CylinderProblem::restore_checkpoint(const std::string &bytes, LoopState &loop) {
  const unsigned rank = Utilities::MPI::this_mpi_process(comm_);
  const unsigned ranks = Utilities::MPI::n_mpi_processes(comm_);
  // Rank 0 checks the checkpoint and tells the others whether it can be used (so that all throw).
  std::string error;
  std::vector<std::string> parts;
  std::string shared;
  if (rank == 0) {
    try {
      const CheckpointHeader h = checkpoint_header(bytes);
      if (h.config_fingerprint != config_fingerprint(config_))
        throw CheckpointError("written by a run of another configuration");
      if (h.ranks != ranks)
        throw CheckpointError("written by a run on " + std::to_string(h.ranks) + " MPI ranks; this one has " +
                              std::to_string(ranks) + " (resume on as many ranks)");
      const std::string body = detail::checkpoint_body(bytes);
      Reader r(body.data(), body.size());
      r(shared);
      parts.resize(ranks);
      for (auto &p : parts) r(p);
      if (!r.at_end()) throw CheckpointError("corrupt: trailing bytes after the state");
    } catch (const CheckpointError &e) {
      error = e.what();
    }
  }
  error = Utilities::MPI::broadcast(comm_, error, 0);
  if (!error.empty()) throw CheckpointError(error);
  // Each rank its own part (point to point from rank 0), and the loop's state for all.
  std::string mine;
  if (rank == 0) {
    for (unsigned k = 1; k < ranks; ++k) {
      const auto size = static_cast<unsigned long long>(parts[k].size());
      MPI_Send(&size, 1, MPI_UNSIGNED_LONG_LONG, k, 0, comm_);
      MPI_Send(parts[k].data(), static_cast<int>(parts[k].size()), MPI_CHAR, k, 1, comm_);
    }
    mine = std::move(parts[0]);
  } else {
    unsigned long long size = 0;
    MPI_Recv(&size, 1, MPI_UNSIGNED_LONG_LONG, 0, 0, comm_, MPI_STATUS_IGNORE);
    mine.resize(size);
    MPI_Recv(mine.data(), static_cast<int>(size), MPI_CHAR, 0, 1, comm_, MPI_STATUS_IGNORE);
  }
  shared = Utilities::MPI::broadcast(comm_, shared, 0);
  error.clear();
  try {
    restore_rank_state(mine);
    Reader r(shared.data(), shared.size());
    loop_fields(r, loop);
    r(samples_);
    r(output_index_);
    std::string xdmf;
    r(xdmf);
    if (!r.at_end()) throw CheckpointError("corrupt: trailing bytes after the run's state");
    std::istringstream in(xdmf);
    boost::archive::binary_iarchive archive(in);
    archive >> xdmf_entries_;
  } catch (const std::exception &e) {
    error = e.what();
  }
  // Every rank throws if one could not take its part.
  const std::vector<std::string> errors = Utilities::MPI::all_gather(comm_, error);
  for (const auto &e : errors)
    if (!e.empty()) throw CheckpointError(e);
}

}  // namespace rockcreep::fem
