// The empirical laws of brittle creep, checked on a set of creep tests (several stress levels of one rock):
//  - Monkman-Grant: the minimum creep rate times the time to failure is about constant,
//    rate_min^m t_f = C with m near 1;
//  - the time of the minimum rate grows in proportion to t_f (t_min = r t_f over decades of t_f);
//  - the semi-log law of rate against stress: log10(rate) = a + b sigma (the exponential, stress-corrosion
//    dependence; b in 1/Pa).
// Pure functions of per-test numbers, the same for lab, DEM and FEM tests.
#pragma once

#include <cstddef>
#include <vector>

namespace rockcreep::analysis {

struct MonkmanGrant {
  std::size_t tests = 0;    // tests used (failed, with a positive rate and t_f)
  double constant = 0;      // C: geometric mean of rate_min t_f (-)
  double log10_spread = 0;  // standard deviation of log10(rate_min t_f) (0 with one test)
  double min_product = 0, max_product = 0;
  double exponent = 0;        // m of log10 t_f = log10 C - m log10 rate_min (0 with fewer than 2 tests)
  double exponent_error = 0;  // its standard error
  double r_squared = 0;
};
// rates (1/s) and t_f (s) per test; tests with a rate or t_f that is not positive and finite are left out.
MonkmanGrant monkman_grant(const std::vector<double> &min_rates, const std::vector<double> &times_to_failure);

struct MinimumTimeLaw {
  std::size_t tests = 0;
  double mean_ratio = 0;  // mean of t_min / t_f
  double min_ratio = 0, max_ratio = 0;
  double log_slope = 0;  // b of log10 t_min = a + b log10 t_f (1: proportional; 0 with < 2 tests)
  double log_slope_error = 0;
  double r_squared = 0;
};
// Times of the minimum rate and times to failure per test (s), from the start of each hold.
MinimumTimeLaw minimum_time_law(const std::vector<double> &times_of_minimum,
                                const std::vector<double> &times_to_failure);

struct SemiLogRateLaw {
  std::size_t tests = 0;
  double slope = 0;  // b of log10(rate) = a + b sigma, per Pa
  double slope_error = 0;
  double intercept = 0;  // a
  double r_squared = 0;
  bool ok = false;  // at least two tests at different stresses
};
// Stress (Pa: sigma1, or the deviatoric stress, as the caller chooses) and rate (1/s) per test; rates that
// are not positive are left out.
SemiLogRateLaw semi_log_rate_law(const std::vector<double> &stresses, const std::vector<double> &rates);

}  // namespace rockcreep::analysis
