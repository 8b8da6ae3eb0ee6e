#include "analysis/creep_laws.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "analysis/line_fit.h"

namespace rockcreep::analysis {

namespace {
bool positive(double v) { return std::isfinite(v) && v > 0; }

void same_length(std::size_t a, std::size_t b, const char *what) {
  if (a != b) throw std::invalid_argument(std::string(what) + ": the two lists differ in length");
}
}  // namespace

MonkmanGrant monkman_grant(const std::vector<double> &min_rates,
                           const std::vector<double> &times_to_failure) {
  same_length(min_rates.size(), times_to_failure.size(), "monkman_grant");
  std::vector<double> log_rate, log_tf, log_product;
  for (std::size_t i = 0; i < min_rates.size(); ++i) {
    if (!positive(min_rates[i]) || !positive(times_to_failure[i])) continue;
    log_rate.push_back(std::log10(min_rates[i]));
    log_tf.push_back(std::log10(times_to_failure[i]));
    log_product.push_back(log_rate.back() + log_tf.back());
  }
  MonkmanGrant m;
  m.tests = log_product.size();
  if (m.tests == 0) return m;
  double mean = 0;
  for (double v : log_product) mean += v;
  mean /= static_cast<double>(m.tests);
  double var = 0;
  for (double v : log_product) var += (v - mean) * (v - mean);
  m.constant = std::pow(10.0, mean);
  m.log10_spread = m.tests > 1 ? std::sqrt(var / static_cast<double>(m.tests - 1)) : 0;
  m.min_product = std::pow(10.0, *std::min_element(log_product.begin(), log_product.end()));
  m.max_product = std::pow(10.0, *std::max_element(log_product.begin(), log_product.end()));
  const LineFit f = fit_line(log_rate, log_tf);
  if (f.ok) m.exponent = -f.slope, m.exponent_error = f.slope_error, m.r_squared = f.r_squared;
  return m;
}

MinimumTimeLaw minimum_time_law(const std::vector<double> &times_of_minimum,
                                const std::vector<double> &times_to_failure) {
  same_length(times_of_minimum.size(), times_to_failure.size(), "minimum_time_law");
  std::vector<double> log_tmin, log_tf, ratio;
  for (std::size_t i = 0; i < times_of_minimum.size(); ++i) {
    if (!positive(times_of_minimum[i]) || !positive(times_to_failure[i])) continue;
    log_tmin.push_back(std::log10(times_of_minimum[i]));
    log_tf.push_back(std::log10(times_to_failure[i]));
    ratio.push_back(times_of_minimum[i] / times_to_failure[i]);
  }
  MinimumTimeLaw m;
  m.tests = ratio.size();
  if (m.tests == 0) return m;
  for (double r : ratio) m.mean_ratio += r;
  m.mean_ratio /= static_cast<double>(m.tests);
  m.min_ratio = *std::min_element(ratio.begin(), ratio.end());
  m.max_ratio = *std::max_element(ratio.begin(), ratio.end());
  const LineFit f = fit_line(log_tf, log_tmin);
  if (f.ok) m.log_slope = f.slope, m.log_slope_error = f.slope_error, m.r_squared = f.r_squared;
  return m;
}

SemiLogRateLaw semi_log_rate_law(const std::vector<double> &stresses, const std::vector<double> &rates) {
  same_length(stresses.size(), rates.size(), "semi_log_rate_law");
  std::vector<double> s, log_rate;
  for (std::size_t i = 0; i < rates.size(); ++i) {
    if (!positive(rates[i]) || !std::isfinite(stresses[i])) continue;
    s.push_back(stresses[i]);
    log_rate.push_back(std::log10(rates[i]));
  }
  SemiLogRateLaw law;
  law.tests = s.size();
  const LineFit f = fit_line(s, log_rate);
  law.ok = f.ok;
  if (f.ok)
    law.slope = f.slope, law.slope_error = f.slope_error, law.intercept = f.intercept,
    law.r_squared = f.r_squared;
  return law;
}

}  // namespace rockcreep::analysis
