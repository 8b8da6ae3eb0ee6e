#include "validation/mohr_coulomb.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rockcreep::validation {

MohrCoulombFit fit_mohr_coulomb(const std::vector<double> &sigma3, const std::vector<double> &sigma1) {
  if (sigma3.size() != sigma1.size())
    throw std::invalid_argument("Mohr-Coulomb fit: " + std::to_string(sigma3.size()) + " sigma3 values but " +
                                std::to_string(sigma1.size()) + " sigma1 values");
  const std::size_t n = sigma3.size();
  if (n < 2) throw std::invalid_argument("Mohr-Coulomb fit: needs at least two points");

  double mean3 = 0, mean1 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mean3 += sigma3[i];
    mean1 += sigma1[i];
  }
  mean3 /= n;
  mean1 /= n;
  double s33 = 0, s31 = 0, s11 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    s33 += (sigma3[i] - mean3) * (sigma3[i] - mean3);
    s31 += (sigma3[i] - mean3) * (sigma1[i] - mean1);
    s11 += (sigma1[i] - mean1) * (sigma1[i] - mean1);
  }
  if (s33 <= 0) throw std::invalid_argument("Mohr-Coulomb fit: all sigma3 values are equal");

  MohrCoulombFit fit;
  fit.points = static_cast<int>(n);
  fit.slope = s31 / s33;
  fit.intercept = mean1 - fit.slope * mean3;
  if (!(fit.slope > 1))
    throw std::invalid_argument("Mohr-Coulomb fit: slope k = " + std::to_string(fit.slope) +
                                " <= 1 gives no positive friction angle");
  const double sin_phi = (fit.slope - 1) / (fit.slope + 1);
  fit.friction_angle = std::asin(sin_phi);
  fit.cohesion = fit.intercept / (2 * std::sqrt(fit.slope));

  double ss_res = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = sigma1[i] - (fit.intercept + fit.slope * sigma3[i]);
    ss_res += r * r;
  }
  fit.rms_residual = std::sqrt(ss_res / n);
  fit.r_squared = s11 > 0 ? 1 - ss_res / s11 : 1;
  return fit;
}

}  // namespace rockcreep::validation
