// Implicit-gradient (Helmholtz) smoothing of the damage drive over a material length (fem/LAW.md §2a).
//
// Given a scalar s at every quadrature point, the smoothed field s_bar solves
//     s_bar - l^2 lap(s_bar) = s   in the specimen,   grad(s_bar) . n = 0 on its boundary,
// discretised with scalar Q_p elements on the cylinder's mesh: (M + l^2 K) s_bar = f, f_i = int N_i s dV.
// A uniform s is reproduced exactly; a peak narrower than l is spread over about l. The matrix does not
// change during a run, so it is assembled once; each smooth() is one CG solve.
#pragma once

#include <deal.II/base/quadrature.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/mapping.h>
#include <deal.II/lac/petsc_precondition.h>
#include <deal.II/lac/petsc_sparse_matrix.h>
#include <deal.II/lac/petsc_vector.h>

#include <vector>

namespace rockcreep::fem {

class NonlocalDrive {
 public:
  NonlocalDrive(const dealii::parallel::distributed::Triangulation<3> &triangulation,
                const dealii::Mapping<3> &mapping, unsigned degree, const dealii::Quadrature<3> &quadrature,
                double length, MPI_Comm communicator);

  // `values`: one per quadrature point of every locally owned cell, cells in active-cell order, points in
  // quadrature order. Returns s_bar at the same points. Collective over the communicator.
  std::vector<double> smooth(const std::vector<double> &values);

  unsigned last_iterations() const { return iterations_; }
  // The last smoothed field (owned entries), where the next CG solve starts: a checkpoint keeps it.
  dealii::PETScWrappers::MPI::Vector &field() { return field_; }
  const dealii::PETScWrappers::MPI::Vector &field() const { return field_; }

 private:
  const dealii::Mapping<3> &mapping_;
  const dealii::FE_Q<3> fe_;
  dealii::DoFHandler<3> dof_handler_;
  const dealii::Quadrature<3> quadrature_;
  MPI_Comm comm_;
  dealii::PETScWrappers::MPI::SparseMatrix matrix_;
  dealii::PETScWrappers::PreconditionJacobi preconditioner_;
  dealii::PETScWrappers::MPI::Vector rhs_, field_, field_ghosted_;
  unsigned iterations_ = 0;
};

}  // namespace rockcreep::fem
