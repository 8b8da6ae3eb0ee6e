// Straight-line least squares, the one slope routine of the project (creep rates, moduli, fits of
// rates against stress). Solved from sums of the centred values x - mean(x), y - mean(y), which stays
// accurate where x spans a small range about a large value (times late in a long hold), without the
// allocation and QR factorisation of a design matrix (local_rates fits a window about every sample).
#pragma once

#include <cstddef>
#include <vector>

namespace rockcreep::analysis {

struct LineFit {
  double slope = 0, intercept = 0;  // y = intercept + slope x
  double slope_error = 0;           // standard error of the slope (0 with two points)
  double r_squared = 0;             // 1 - SS_res / SS_tot (1 when y is constant)
  std::size_t points = 0;
  bool ok = false;  // false with fewer than two points or all x equal: slope and intercept are then 0
};

// Fit over the points i in [first, last) of x and y (same length).
LineFit fit_line(const std::vector<double> &x, const std::vector<double> &y, std::size_t first,
                 std::size_t last);
inline LineFit fit_line(const std::vector<double> &x, const std::vector<double> &y) {
  return fit_line(x, y, 0, x.size());
}

}  // namespace rockcreep::analysis
