#include "analysis/line_fit.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

namespace rockcreep::analysis {

LineFit fit_line(const std::vector<double> &x, const std::vector<double> &y, std::size_t first,
                 std::size_t last) {
  if (x.size() != y.size()) throw std::invalid_argument("fit_line: x and y differ in length");
  last = std::min(last, x.size());
  LineFit f;
  if (last <= first || last - first < 2) return f;
  const Eigen::Index n = static_cast<Eigen::Index>(last - first);
  const Eigen::Map<const Eigen::VectorXd> xs(x.data() + first, n), ys(y.data() + first, n);
  const double mx = xs.mean();
  Eigen::MatrixXd a(n, 2);
  a.col(0).setOnes();
  a.col(1) = xs.array() - mx;
  if (!(a.col(1).squaredNorm() > 0)) return f;
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  const Eigen::Vector2d c = qr.solve(ys);
  f.points = static_cast<std::size_t>(n);
  f.slope = c(1);
  f.intercept = c(0) - c(1) * mx;
  const Eigen::VectorXd res = ys - a * c;
  const double ss_res = res.squaredNorm();
  const double ss_tot = (ys.array() - ys.mean()).matrix().squaredNorm();
  f.r_squared = ss_tot > 0 ? 1 - ss_res / ss_tot : 1;
  f.slope_error = n > 2 ? std::sqrt(ss_res / static_cast<double>(n - 2) / a.col(1).squaredNorm()) : 0;
  f.ok = std::isfinite(f.slope) && std::isfinite(f.intercept);
  if (!f.ok) f.slope = f.intercept = 0;
  return f;
}

}  // namespace rockcreep::analysis
