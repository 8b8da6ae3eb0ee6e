// The cell tangent matrix of a vector displacement element with three components from the consistent
// tangents at its quadrature points, shared by the 3D cylinder and the generalised plane strain opening
// (2D cells whose displacement has x, y and z components; the z gradient is zero there).
#pragma once

#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/full_matrix.h>

#include <array>
#include <memory>
#include <vector>

#include "fem/law.h"

namespace rockcreep::fem::detail {

using dealii::FullMatrix;
using dealii::Tensor;

// The tangent as a plain array C[i][j][k][l], from the storage of SymmetricTensor<4> (a 6x6 table over
// the independent index pairs 00, 11, 22, 01, 02, 12).
inline void to_array(const Tangent &t, double (&c)[3][3][3][3]) {
  static constexpr unsigned pair[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};
  for (unsigned i = 0; i < 3; ++i)
    for (unsigned j = 0; j < 3; ++j)
      for (unsigned k = 0; k < 3; ++k)
        for (unsigned l = 0; l < 3; ++l) c[i][j][k][l] = t.access_raw_entry(6 * pair[i][j] + pair[k][l]);
}

// Adds JxW * sym_grad(N_i) : C : sym_grad(N_j) to the cell matrix. The dofs of the vector element come
// in triples (x, y, z components) of one scalar shape function a with gradient g_a, so with the minor
// symmetries of C the 3x3 block of the scalar functions a, b is
//     K_(3a+c)(3b+d) = sum_mn C[c][m][d][n] g_a[m] g_b[n],
// summed as w_a[c][d][n] = JxW sum_m g_a[m] C[c][m][d][n], then K = sum_n w_a[c][d][n] g_b[n] (fixed-size
// inner loops the compiler unrolls). For a symmetric tangent only the blocks b >= a are computed.
inline void add_tangent(const std::vector<Tensor<1, 3>> &grads, const double (&c)[3][3][3][3], double JxW,
                        bool symmetric, FullMatrix<double> &cell_matrix,
                        std::vector<std::array<double, 27>> &work) {
  const unsigned n = grads.size();
  for (unsigned a = 0; a < n; ++a) {
    const Tensor<1, 3> &g = grads[a];
    double *w = work[a].data();
    for (unsigned k = 0; k < 3; ++k)
      for (unsigned d = 0; d < 3; ++d)
        for (unsigned p = 0; p < 3; ++p)
          w[9 * k + 3 * d + p] = JxW * (g[0] * c[k][0][d][p] + g[1] * c[k][1][d][p] + g[2] * c[k][2][d][p]);
  }
  for (unsigned a = 0; a < n; ++a) {
    const double *w = work[a].data();
    for (unsigned b = symmetric ? a : 0; b < n; ++b) {
      const Tensor<1, 3> &g = grads[b];
      for (unsigned k = 0; k < 3; ++k) {
        double *row = &cell_matrix(3 * a + k, 3 * b);
        for (unsigned d = 0; d < 3; ++d)
          row[d] += w[9 * k + 3 * d] * g[0] + w[9 * k + 3 * d + 1] * g[1] + w[9 * k + 3 * d + 2] * g[2];
      }
    }
  }
}

// The cell's tangent matrix from the tangents stored at its quadrature points. A cell whose points all
// have symmetric tangents gets only its upper triangle computed, then mirrored. Needs the dofs numbered
// in (x, y, z) triples of one scalar shape function, as FESystem numbers FE_Q of degree 1 and 2.
template <int dim>
class CellTangent {
 public:
  explicit CellTangent(const dealii::FiniteElement<dim> &fe)
      : n_(fe.n_dofs_per_cell()), grads_(n_ / 3), work_(n_ / 3) {
    for (unsigned i = 0; i < n_; ++i)
      AssertThrow(
          fe.system_to_component_index(i).first == i % 3 && fe.system_to_base_index(i).second == i / 3,
          dealii::ExcMessage("fem: cell dofs not in (x, y, z) triples"));
  }
  // `points` holds the quadrature points' data (members `tangent` and `symmetric`).
  template <class PointData>
  void compute(const dealii::FEValues<dim> &fe_values, const std::vector<std::shared_ptr<PointData>> &points,
               FullMatrix<double> &cell_matrix) {
    cell_matrix = 0;
    bool symmetric = true;
    for (const auto &p : points) symmetric = symmetric && p->symmetric;
    double c[3][3][3][3];
    for (unsigned q = 0; q < points.size(); ++q) {
      for (unsigned a = 0; a < grads_.size(); ++a) {
        const Tensor<1, dim> g = fe_values.shape_grad(3 * a, q);
        grads_[a] = Tensor<1, 3>();
        for (unsigned d = 0; d < dim; ++d) grads_[a][d] = g[d];
      }
      to_array(points[q]->tangent, c);
      add_tangent(grads_, c, fe_values.JxW(q), symmetric, cell_matrix, work_);
    }
    if (symmetric)
      for (unsigned i = 0; i < n_; ++i)
        for (unsigned j = 0; j < i; ++j) cell_matrix(i, j) = cell_matrix(j, i);
  }

 private:
  unsigned n_;
  std::vector<Tensor<1, 3>> grads_;  // of the scalar shape functions at one quadrature point
  std::vector<std::array<double, 27>> work_;
};

}  // namespace rockcreep::fem::detail
