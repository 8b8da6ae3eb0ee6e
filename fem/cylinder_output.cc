// Cylinder problem, part 4: specimen-scale measurements (as a lab would take them) and field output
// (XDMF + HDF5, one .h5 per output time, one .xdmf for the series). Rank 0 gathers every rank's patches
// and writes them as one mesh, so that a vertex on a partition boundary is one node, as on one rank
// (DataOut::write_hdf5_parallel writes each rank's own nodes, and so the shared ones once per rank).
#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "fem/cylinder_problem.h"

namespace rockcreep::fem {

using namespace dealii;

// Axial strain from the mean end displacements over the height; lateral strain from the mean radial
// displacement over radius of the hull's middle half (|x| <= H/4), like a circumferential gauge (a square
// section: the mean outward displacement of its sides over half the side); axial stress as the volume
// average of -sigma_xx, which equals the end force over the (discrete) section.
Measurements CylinderProblem::measure(const AssemblyStats &stats) const {
  const double H = config_.mesh.height;
  FEFaceValues<3> fv(mapping_, fe_, face_quadrature_,
                     update_values | update_quadrature_points | update_normal_vectors | update_JxW_values);
  const bool round = config_.mesh.shape == SectionShape::Round;
  const double half_width = config_.mesh.diameter / 2;
  const FEValuesExtractors::Vector displacement(0);
  std::vector<Tensor<1, 3>> u(face_quadrature_.size());
  double sums[6] = {0, 0, 0, 0, 0, 0};  // end1 ux*da, end1 da, end2 ux*da, end2 da, hull ur/r*da, hull da
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    for (const auto f : cell->face_indices()) {
      if (!cell->face(f)->at_boundary()) continue;
      const auto id = cell->face(f)->boundary_id();
      if (id == 0 && std::abs(cell->face(f)->center()[0]) > H / 4) continue;
      fv.reinit(cell, f);
      fv[displacement].get_function_values(solution_ghosted_, u);
      for (unsigned q = 0; q < face_quadrature_.size(); ++q) {
        const double da = fv.JxW(q);
        if (id == 1 || id == 2) {
          sums[2 * (id - 1)] += u[q][0] * da;
          sums[2 * (id - 1) + 1] += da;
        } else if (round) {
          const Point<3> &p = fv.quadrature_point(q);
          const double r2 = p[1] * p[1] + p[2] * p[2];
          sums[4] += (u[q][1] * p[1] + u[q][2] * p[2]) / r2 * da;
          sums[5] += da;
        } else {
          sums[4] += u[q] * fv.normal_vector(q) / half_width * da;
          sums[5] += da;
        }
      }
    }
  }
  Utilities::MPI::sum(ArrayView<const double>(sums, 6), comm_, ArrayView<double>(sums, 6));
  Measurements m;
  const double u1 = sums[0] / sums[1], u2 = sums[2] / sums[3];
  m.platen_displacement = u2;
  m.axial_strain = (u1 - u2) / H;
  m.lateral_strain = -sums[4] / sums[5];
  m.axial_stress = stats.volume > 0 ? -stats.integral_sigma_xx / stats.volume : 0;
  m.max_damage = stats.max_damage;
  m.mean_damage = stats.volume > 0 ? stats.integral_damage / stats.volume : 0;
  m.damaged_fraction = stats.volume > 0 ? stats.damaged_volume / stats.volume : 0;
  m.yielded_fraction = stats.volume > 0 ? stats.yielded_volume / stats.volume : 0;
  m.damaged_depth = stats.damaged_depth;
  m.yielded_depth = stats.yielded_depth;
  m.max_surface_damage = stats.max_surface_damage;
  return m;
}

namespace {

using FieldPatch = DataOutBase::Patch<3, 3>;
using NonscalarRanges = std::vector<std::tuple<unsigned int, unsigned int, std::string,
                                               DataComponentInterpretation::DataComponentInterpretation>>;

// DataOut with its dataset names and vector ranges readable, for the gathered copy below.
class FieldDataOut : public DataOut<3> {
 public:
  using DataOut<3>::get_dataset_names;
  using DataOut<3>::get_nonscalar_data_ranges;
};

// Patches gathered from every rank, written by the DataOutInterface writers.
class GatheredPatches : public DataOutInterface<3, 3> {
 public:
  std::vector<FieldPatch> patches;
  std::vector<std::string> names;
  NonscalarRanges ranges;

 protected:
  const std::vector<FieldPatch> &get_patches() const override { return patches; }
  std::vector<std::string> get_dataset_names() const override { return names; }
  NonscalarRanges get_nonscalar_data_ranges() const override { return ranges; }
};

// A rank's patches as numbers (hexahedra: vertices, neighbours, subdivisions, whether the data rows end
// with the points, the data table). Every integer involved is exact in a double.
std::vector<double> pack_patches(const std::vector<FieldPatch> &patches) {
  std::vector<double> out{static_cast<double>(patches.size())};
  for (const FieldPatch &p : patches) {
    AssertThrow(p.reference_cell == ReferenceCells::Hexahedron, ExcMessage("field output: hexahedra only"));
    for (const auto &v : p.vertices)
      for (unsigned d = 0; d < 3; ++d) out.push_back(v[d]);
    for (const unsigned n : p.neighbors) out.push_back(n);
    out.push_back(p.n_subdivisions);
    out.push_back(p.points_are_available ? 1 : 0);
    out.push_back(p.data.n_rows());
    out.push_back(p.data.n_cols());
    for (unsigned r = 0; r < p.data.n_rows(); ++r)
      for (unsigned c = 0; c < p.data.n_cols(); ++c) out.push_back(p.data(r, c));
  }
  return out;
}

// Appends the patches of `in` (pack_patches) to `patches`, numbered (and their neighbours) on from those
// already there.
void unpack_patches(const std::vector<double> &in, std::vector<FieldPatch> &patches) {
  std::size_t i = 0;
  const auto next = [&]() { return in.at(i++); };
  const auto count = static_cast<std::size_t>(next());
  const unsigned offset = patches.size();
  for (std::size_t k = 0; k < count; ++k) {
    FieldPatch p;
    p.reference_cell = ReferenceCells::Hexahedron;
    for (auto &v : p.vertices)
      for (unsigned d = 0; d < 3; ++d) v[d] = next();
    for (unsigned &n : p.neighbors) {
      const double x = next();
      n = x == FieldPatch::no_neighbor ? FieldPatch::no_neighbor : offset + static_cast<unsigned>(x);
    }
    p.patch_index = offset + k;
    p.n_subdivisions = static_cast<unsigned>(next());
    p.points_are_available = next() != 0;
    const auto rows = static_cast<unsigned>(next()), cols = static_cast<unsigned>(next());
    p.data.reinit(rows, cols);
    for (unsigned r = 0; r < rows; ++r)
      for (unsigned c = 0; c < cols; ++c) p.data(r, c) = static_cast<float>(next());
    patches.push_back(std::move(p));
  }
}

}  // namespace

// Fields for ParaView: the displacement (nodal), and cell averages over the quadrature points of the
// damage, the equivalent stress, the viscoplastic strain, and the six components of the stress and of the
// total strain. Stress and strain follow the rock-mechanics signs (compression and shortening positive:
// stress_xx = -sigma_xx, strain_xx = -epsilon_xx); x is the axis. Written to a temporary name and renamed
// once complete, so that a killed run leaves no file that looks whole.
void CylinderProblem::output_results(const std::string &stem, unsigned index, double time) {
  static const char *const component_names[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};
  static const unsigned component_index[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  const unsigned n_q = quadrature_.size();
  const std::size_t n_cells = triangulation_.n_active_cells();
  Vector<float> damage(n_cells), seq(n_cells), sxx(n_cells), gamma(n_cells);
  std::vector<Vector<float>> stress(6, Vector<float>(n_cells)), strain(6, Vector<float>(n_cells));
  FEValues<3> fe_values(mapping_, fe_, quadrature_, update_gradients);
  const FEValuesExtractors::Vector displacement(0);
  std::vector<SymmetricTensor<2, 3>> eps(n_q);
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    fe_values[displacement].get_function_symmetric_gradients(solution_ghosted_, eps);
    const auto history = quadrature_point_history_.get_data(cell);
    double d = 0, s = 0, x = 0, g = 0, sig[6] = {0, 0, 0, 0, 0, 0}, e[6] = {0, 0, 0, 0, 0, 0};
    for (unsigned q = 0; q < n_q; ++q) {
      d += history[q]->old_state.damage;
      s += history[q]->equivalent_stress;
      x += -history[q]->stress[0][0];
      g += history[q]->old_state.accumulated_viscoplastic_strain;
      for (unsigned c = 0; c < 6; ++c) {
        sig[c] -= history[q]->stress[component_index[c][0]][component_index[c][1]];
        e[c] -= eps[q][component_index[c][0]][component_index[c][1]];
      }
    }
    const auto i = cell->active_cell_index();
    damage[i] = d / n_q, seq[i] = s / n_q, sxx[i] = x / n_q, gamma[i] = g / n_q;
    for (unsigned c = 0; c < 6; ++c) stress[c][i] = sig[c] / n_q, strain[c][i] = e[c] / n_q;
  }
  FieldDataOut data_out;
  data_out.attach_dof_handler(dof_handler_);
  std::vector<DataComponentInterpretation::DataComponentInterpretation> vector_kind(
      3, DataComponentInterpretation::component_is_part_of_vector);
  data_out.add_data_vector(solution_ghosted_, std::vector<std::string>(3, "displacement"),
                           DataOut<3>::type_dof_data, vector_kind);
  data_out.add_data_vector(damage, "damage");
  data_out.add_data_vector(seq, "equivalent_stress");
  data_out.add_data_vector(sxx, "axial_stress");
  data_out.add_data_vector(gamma, "viscoplastic_strain");
  for (unsigned c = 0; c < 6; ++c) {
    data_out.add_data_vector(stress[c], std::string("stress_") + component_names[c]);
    data_out.add_data_vector(strain[c], std::string("strain_") + component_names[c]);
  }
  data_out.build_patches(mapping_, config_.mesh.degree);

  std::ostringstream name;
  name << stem << "-" << std::setw(4) << std::setfill('0') << index << ".h5";
  const std::string h5 = name.str(), tmp = h5 + ".tmp";
  const std::string h5_base = h5.substr(h5.find_last_of('/') + 1);
  const std::vector<std::vector<double>> gathered =
      Utilities::MPI::gather(comm_, pack_patches(data_out.get_patches()), 0);
  if (Utilities::MPI::this_mpi_process(comm_) == 0) {
    GatheredPatches all;
    for (const auto &rank : gathered) unpack_patches(rank, all.patches);
    all.names = data_out.get_dataset_names();
    all.ranges = data_out.get_nonscalar_data_ranges();
    // Merging duplicate vertices makes the nodes shared by neighbouring cells (of any rank) one node.
    DataOutBase::DataOutFilter filter(DataOutBase::DataOutFilterFlags(true, true));
    all.write_filtered_data(filter);
    all.write_hdf5_parallel(filter, tmp, MPI_COMM_SELF);
    xdmf_entries_.push_back(all.create_xdmf_entry(filter, h5_base, time, MPI_COMM_SELF));
    const std::string xdmf = stem + ".xdmf";
    all.write_xdmf_file(xdmf_entries_, xdmf + ".tmp", MPI_COMM_SELF);
    std::rename(tmp.c_str(), h5.c_str());
    std::rename((xdmf + ".tmp").c_str(), xdmf.c_str());
  }
  MPI_Barrier(comm_);
}

}  // namespace rockcreep::fem
