#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "validation/csv.h"
#include "validation/mohr_coulomb.h"

using namespace rockcreep::validation;

namespace {
const std::string data_dir = ROCKCREEP_VALIDATION_DATA_DIR;
const double pi = std::acos(-1.0);
}  // namespace

// Points exactly on the envelope of c = 15 MPa, phi = 35 deg give those back to round-off.
TEST(validation_MohrCoulomb, RecoversSyntheticEnvelope) {
  const double c = 15, phi = 35 * pi / 180;
  const double k = (1 + std::sin(phi)) / (1 - std::sin(phi));
  const double ucs = 2 * c * std::cos(phi) / (1 - std::sin(phi));
  std::vector<double> s3{0, 5, 10, 20, 30, 40}, s1;
  for (double x : s3) s1.push_back(ucs + k * x);
  const auto fit = fit_mohr_coulomb(s3, s1);
  EXPECT_NEAR(fit.cohesion, c, 1e-10);
  EXPECT_NEAR(fit.friction_angle, phi, 1e-12);
  EXPECT_NEAR(fit.intercept, ucs, 1e-10);
  EXPECT_NEAR(fit.slope, k, 1e-12);
  EXPECT_NEAR(fit.r_squared, 1, 1e-12);
  EXPECT_NEAR(fit.rms_residual, 0, 1e-10);
  EXPECT_EQ(fit.points, 6);
}

// Symmetric noise (+e, -e at each sigma3) leaves the least-squares line unchanged.
TEST(validation_MohrCoulomb, SymmetricNoiseCancels) {
  std::vector<double> s3, s1;
  for (double x : {0.0, 10.0, 20.0}) {
    s3.insert(s3.end(), {x, x});
    s1.insert(s1.end(), {50 + 4 * x + 3, 50 + 4 * x - 3});
  }
  const auto fit = fit_mohr_coulomb(s3, s1);
  EXPECT_NEAR(fit.slope, 4, 1e-12);
  EXPECT_NEAR(fit.intercept, 50, 1e-12);
  EXPECT_NEAR(fit.rms_residual, 3, 1e-12);
  EXPECT_NEAR(fit.friction_angle, std::asin(3.0 / 5.0), 1e-12);
  EXPECT_NEAR(fit.cohesion, 50 / (2 * 2.0), 1e-12);
}

TEST(validation_MohrCoulomb, RejectsDegenerateInput) {
  EXPECT_THROW(fit_mohr_coulomb({1}, {2}), std::invalid_argument);
  EXPECT_THROW(fit_mohr_coulomb({1, 2}, {2}), std::invalid_argument);
  EXPECT_THROW(fit_mohr_coulomb({5, 5}, {2, 3}), std::invalid_argument);
  EXPECT_THROW(fit_mohr_coulomb({0, 10}, {50, 55}), std::invalid_argument);  // k = 0.5
}

// Berea sandstone, effective stresses (Bernabe & Brace 1990): reference numbers from an independent
// least-squares fit (numpy.polyfit) of the same 12 points: k = 3.20007, sigma_c = 100.081 MPa,
// phi = 31.589 deg, c = 27.973 MPa, R^2 = 0.96934.
TEST(validation_MohrCoulomb, BereaSandstone) {
  const auto t = read_csv(data_dir + "/lab/berea_sandstone_triaxial_bernabe_brace1990.csv");
  const auto fit = fit_mohr_coulomb(t.numbers("sig3_eff_MPa"), t.numbers("sig1_eff_MPa"));
  EXPECT_EQ(fit.points, 12);
  EXPECT_NEAR(fit.slope, 3.200073286918287, 1e-9);
  EXPECT_NEAR(fit.intercept, 100.08089043605719, 1e-7);
  EXPECT_NEAR(fit.friction_angle * 180 / pi, 31.58869438516126, 1e-7);
  EXPECT_NEAR(fit.cohesion, 27.973138962120967, 1e-7);
  EXPECT_NEAR(fit.r_squared, 0.9693395165972258, 1e-9);
}
