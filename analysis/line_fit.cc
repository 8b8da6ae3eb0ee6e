#include "analysis/line_fit.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rockcreep::analysis {

LineFit fit_line(const std::vector<double> &x, const std::vector<double> &y, std::size_t first,
                 std::size_t last) {
  if (x.size() != y.size()) throw std::invalid_argument("fit_line: x and y differ in length");
  last = std::min(last, x.size());
  LineFit f;
  if (last <= first || last - first < 2) return f;
  const std::size_t n = last - first;
  // Centred sums: the slope is sum dx dy / sum dx^2 with dx = x - mean(x), dy = y - mean(y).
  double mx = 0, my = 0;
  for (std::size_t i = first; i < last; ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(n), my /= static_cast<double>(n);
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t i = first; i < last; ++i) {
    const double dx = x[i] - mx, dy = y[i] - my;
    sxx += dx * dx, sxy += dx * dy, syy += dy * dy;
  }
  if (!(sxx > 0)) return f;
  const double slope = sxy / sxx;
  // The residuals summed directly (syy - slope sxy cancels where the line fits closely).
  double ss_res = 0;
  for (std::size_t i = first; i < last; ++i) {
    const double r = (y[i] - my) - slope * (x[i] - mx);
    ss_res += r * r;
  }
  f.points = n;
  f.slope = slope;
  f.intercept = my - slope * mx;
  f.r_squared = syy > 0 ? 1 - ss_res / syy : 1;
  f.slope_error = n > 2 ? std::sqrt(ss_res / static_cast<double>(n - 2) / sxx) : 0;
  f.ok = std::isfinite(f.slope) && std::isfinite(f.intercept);
  if (!f.ok) f.slope = f.intercept = 0;
  return f;
}

}  // namespace rockcreep::analysis
