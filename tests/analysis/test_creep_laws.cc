// The empirical creep laws (analysis/creep_laws.h) on sets of tests that follow them exactly, with known
// scatter, and with tests that must be left out.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "analysis/creep_laws.h"

namespace ra = rockcreep::analysis;

TEST(CreepLaws, MonkmanGrantRecoversItsConstantExponentAndSpread) {
  std::vector<double> rates = {1e-9, 1e-8, 1e-7, 1e-6}, tf;
  for (double r : rates) tf.push_back(0.01 / r);
  ra::MonkmanGrant m = ra::monkman_grant(rates, tf);
  EXPECT_EQ(m.tests, 4u);
  EXPECT_NEAR(m.constant, 0.01, 1e-12);
  EXPECT_NEAR(m.log10_spread, 0, 1e-12);
  EXPECT_NEAR(m.exponent, 1, 1e-12);
  EXPECT_NEAR(m.r_squared, 1, 1e-12);

  // Scatter of x2, x0.5 and x1 about C: the geometric mean stays, the spread is that of log10 of them.
  tf = {2 * 0.01 / 1e-9, 0.5 * 0.01 / 1e-8, 0.01 / 1e-7};
  rates = {1e-9, 1e-8, 1e-7};
  m = ra::monkman_grant(rates, tf);
  EXPECT_NEAR(m.constant, 0.01, 1e-12);
  EXPECT_NEAR(m.log10_spread, std::log10(2.0), 1e-12);
  EXPECT_NEAR(m.min_product, 0.005, 1e-14);
  EXPECT_NEAR(m.max_product, 0.02, 1e-14);

  // rate^0.8 t_f = C: the exponent is 0.8; a run-out (no t_f) and a zero rate are left out.
  rates = {1e-9, 1e-8, 0, 1e-7, 1e-6};
  tf.clear();
  for (double r : rates) tf.push_back(r > 0 ? 0.01 / std::pow(r, 0.8) : 1e5);
  tf[3] = std::numeric_limits<double>::quiet_NaN();
  m = ra::monkman_grant(rates, tf);
  EXPECT_EQ(m.tests, 3u);
  EXPECT_NEAR(m.exponent, 0.8, 1e-10);
  EXPECT_THROW(ra::monkman_grant({1e-9}, {}), std::invalid_argument);
}

TEST(CreepLaws, TheMinimumComesAtAFixedFractionOfTheTimeToFailure) {
  const std::vector<double> tf = {1e3, 1e4, 1e5, 1e6, 1e7};
  std::vector<double> tmin;
  for (double t : tf) tmin.push_back(0.6 * t);
  ra::MinimumTimeLaw m = ra::minimum_time_law(tmin, tf);
  EXPECT_EQ(m.tests, 5u);
  EXPECT_NEAR(m.mean_ratio, 0.6, 1e-12);
  EXPECT_NEAR(m.log_slope, 1, 1e-12);
  // t_min = 0.1 t_f^1.1: the log-log slope says the minimum comes later and later.
  tmin.clear();
  for (double t : tf) tmin.push_back(0.1 * std::pow(t, 1.1));
  m = ra::minimum_time_law(tmin, tf);
  EXPECT_NEAR(m.log_slope, 1.1, 1e-10);
  EXPECT_NEAR(m.min_ratio, 0.1 * std::pow(1e3, 0.1), 1e-12);
}

TEST(CreepLaws, SemiLogSlopeOfRateAgainstStress) {
  // rate = 1e-12 x 10^(sigma / 5 MPa): a decade per 5 MPa.
  std::vector<double> s = {30e6, 35e6, 40e6, 45e6}, rates;
  for (double v : s) rates.push_back(1e-12 * std::pow(10.0, v / 5e6));
  ra::SemiLogRateLaw law = ra::semi_log_rate_law(s, rates);
  EXPECT_TRUE(law.ok);
  EXPECT_EQ(law.tests, 4u);
  EXPECT_NEAR(law.slope, 1 / 5e6, 1e-18);
  EXPECT_NEAR(law.intercept, -12, 1e-9);
  EXPECT_NEAR(law.r_squared, 1, 1e-12);
  // One usable test gives no slope.
  law = ra::semi_log_rate_law({30e6, 35e6}, {1e-9, 0});
  EXPECT_FALSE(law.ok);
  EXPECT_EQ(law.tests, 1u);
}
