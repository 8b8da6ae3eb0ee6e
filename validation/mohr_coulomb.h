// Mohr-Coulomb strength envelope from triaxial peak stresses.
//
// In principal stresses (compression positive) the Mohr-Coulomb criterion is the straight line
//     sigma1 = sigma_c + k sigma3,   k = (1 + sin phi) / (1 - sin phi),   sigma_c = 2 c cos phi / (1 - sin
//     phi),
// so an ordinary least-squares line through (sigma3, sigma1) gives the friction angle
// phi = asin((k - 1)/(k + 1)) and the cohesion c = sigma_c / (2 sqrt(k)) (Jaeger, Cook & Zimmerman 2007,
// §4.5).
#pragma once

#include <vector>

namespace rockcreep::validation {

struct MohrCoulombFit {
  double intercept = 0;       // sigma_c, same unit as the input (uniaxial strength of the envelope)
  double slope = 0;           // k, -
  double cohesion = 0;        // c, same unit as the input
  double friction_angle = 0;  // phi, rad
  double r_squared = 0;       // coefficient of determination of the line
  double rms_residual = 0;    // root-mean-square of sigma1 - fit, same unit as the input
  int points = 0;
};

// Least-squares fit; throws std::invalid_argument for fewer than two points, sizes that differ, all sigma3
// equal, or a slope k <= 1 (no positive friction angle).
MohrCoulombFit fit_mohr_coulomb(const std::vector<double> &sigma3, const std::vector<double> &sigma1);

}  // namespace rockcreep::validation
