// The nonlocal damage drive (fem/nonlocal_drive.h, fem/LAW.md §2a): the Helmholtz smoothing against its
// closed forms, and its effect on the cylinder (none for a uniform field).
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/grid_generator.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "fem/cylinder.h"
#include "fem/nonlocal_drive.h"
#include "fem/run.h"
#include "fem_test_util.h"

using namespace rockcreep::fem;
using namespace rockcreep::fem::testing;

namespace {

constexpr double kRadius = 0.025, kHalfLength = 0.05, kPi = 3.141592653589793;

// Largest error of the smoothed s = cos(k x) at the quadrature points of a refined cylinder, relative to
// its amplitude. cos(k x) with k = 2 pi / height satisfies the zero-flux condition on the ends and the hull,
// so it is an eigenfunction: s_bar = cos(k x) / (1 + l^2 k^2).
double cosine_error(int refinements, double length, double &factor) {
  ensure_mpi_and_petsc();
  dealii::parallel::distributed::Triangulation<3> tria(MPI_COMM_WORLD);
  dealii::GridGenerator::subdivided_cylinder(tria, 4, kRadius, kHalfLength);
  tria.refine_global(refinements);
  const dealii::MappingQ<3> mapping(1);
  const dealii::QGauss<3> quadrature(2);
  NonlocalDrive drive(tria, mapping, 1, quadrature, length, MPI_COMM_WORLD);

  const double k = kPi / kHalfLength;
  factor = 1 / (1 + length * length * k * k);
  const dealii::FE_Q<3> fe(1);
  dealii::FEValues<3> fe_values(mapping, fe, quadrature, dealii::update_quadrature_points);
  std::vector<double> s, x;
  for (const auto &cell : tria.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fe_values.reinit(cell);
    for (const auto &p : fe_values.get_quadrature_points()) {
      s.push_back(std::cos(k * p[0]));
      x.push_back(p[0]);
    }
  }
  const std::vector<double> s_bar = drive.smooth(s);
  EXPECT_EQ(s_bar.size(), s.size());
  EXPECT_GT(drive.last_iterations(), 0u);
  double worst = 0;
  for (std::size_t i = 0; i < s.size(); ++i) worst = std::max(worst, std::abs(s_bar[i] - factor * s[i]));
  return worst;
}

}  // namespace

TEST(fem_Nonlocal, UniformFieldIsReproduced) {
  ensure_mpi_and_petsc();
  dealii::parallel::distributed::Triangulation<3> tria(MPI_COMM_WORLD);
  dealii::GridGenerator::subdivided_cylinder(tria, 2, kRadius, kHalfLength);
  tria.refine_global(1);
  const dealii::MappingQ<3> mapping(1);
  const dealii::QGauss<3> quadrature(2);
  NonlocalDrive drive(tria, mapping, 1, quadrature, 0.01, MPI_COMM_WORLD);
  const std::vector<double> s(tria.n_locally_owned_active_cells() * quadrature.size(), 30e6);
  for (const double v : drive.smooth(s)) EXPECT_NEAR(v, 30e6, 1e-9 * 30e6);
  // A zero field needs no solve.
  for (const double v : drive.smooth(std::vector<double>(s.size(), 0.0))) EXPECT_EQ(v, 0.0);
}

// The smoothing damps a cosine along the axis by 1/(1 + l^2 k^2), second-order accurate in the cell size.
TEST(fem_Nonlocal, CosineIsDampedAsTheClosedForm) {
  double factor = 0;
  const double e1 = cosine_error(1, 0.01, factor), e2 = cosine_error(2, 0.01, factor);
  EXPECT_NEAR(factor, 1 / (1 + std::pow(0.01 * kPi / kHalfLength, 2)), 1e-15);
  std::printf("cosine, l = 10 mm (factor %.4f): error %.3g (refinement 1), %.3g (refinement 2)\n", factor, e1,
              e2);
  EXPECT_LT(e2, 0.02);
  EXPECT_LT(e2, e1 / 3);  // second order: about e1 / 4
}

// A uniform stress field (frictionless ends) gets a zero offset, so the nonlocal drive gives the local
// law's creep curve exactly.
TEST(fem_Nonlocal, FrictionlessCreepIsUnchanged) {
  double tf[2];
  for (int i = 0; i < 2; ++i) {
    Config c;
    c.material = fast_creep_material();
    c.material.nonlocal_length = i == 0 ? 0.0 : 0.01;
    c.mesh = coarse_mesh();
    c.solver.initial_timestep = 10;
    c.solver.max_timestep = 2000;
    c.protocol.push_back(load_stress(0.8 * c.material.reference_ucs));
    c.protocol.push_back(hold(std::numeric_limits<double>::infinity(), 0, true));
    Recorder rec;
    const Result result = run(c, rec);
    ASSERT_EQ(result.status, RunStatus::Failed);
    tf[i] = result.time_to_failure;
  }
  EXPECT_LT(rel(tf[1], tf[0]), 1e-6) << "t_f local " << tf[0] << " s, nonlocal " << tf[1] << " s";
}
