#include "coupling/least_squares.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rockcreep::coupling {

bool solve_linear(std::vector<double> a, std::vector<double> b, std::vector<double> &x) {
  const std::size_t n = b.size();
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t p = c;
    for (std::size_t r = c + 1; r < n; ++r)
      if (std::fabs(a[r * n + c]) > std::fabs(a[p * n + c])) p = r;
    if (std::fabs(a[p * n + c]) < 1e-300) return false;
    if (p != c) {
      for (std::size_t k = 0; k < n; ++k) std::swap(a[c * n + k], a[p * n + k]);
      std::swap(b[c], b[p]);
    }
    for (std::size_t r = c + 1; r < n; ++r) {
      const double f = a[r * n + c] / a[c * n + c];
      for (std::size_t k = c; k < n; ++k) a[r * n + k] -= f * a[c * n + k];
      b[r] -= f * b[c];
    }
  }
  x.assign(n, 0.0);
  for (std::size_t c = n; c-- > 0;) {
    double s = b[c];
    for (std::size_t k = c + 1; k < n; ++k) s -= a[c * n + k] * x[k];
    x[c] = s / a[c * n + c];
  }
  return true;
}

// ---- Trust-region Levenberg-Marquardt with Broyden updates ----------------------------------------------

struct Problem {
  std::size_t n = 0;                                                          // parameters
  std::vector<double> lo, hi;                                                 // bounds on x
  std::vector<double> fd_step;                                                // forward-difference steps
  std::function<std::vector<double>(const std::vector<double> &)> residuals;  // one evaluation each
  std::function<bool(const std::vector<double> &)> done;                      // success test on residuals
};

struct Solution {
  std::vector<double> x, r;
  int evaluations = 0;
};

double norm2(const std::vector<double> &r) {
  double s = 0;
  for (double x : r) s += x * x;
  return s;
}

namespace {

// The LM step for J dx ~ -r within |dx_j| <= radius x scale_j (damping raised until it fits), computed in
// the scaled parameters dx_j / scale_j.
std::vector<double> lm_step(const std::vector<std::vector<double>> &J, const std::vector<double> &r,
                            const std::vector<double> &scale, double radius) {
  const std::size_t m = r.size(), n = scale.size();
  std::vector<double> jtj(n * n, 0.0), jtr(n, 0.0);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t a = 0; a < n; ++a) {
      jtr[a] -= J[i][a] * scale[a] * r[i];
      for (std::size_t b = 0; b < n; ++b) jtj[a * n + b] += J[i][a] * scale[a] * J[i][b] * scale[b];
    }
  double trace = 0;
  for (std::size_t a = 0; a < n; ++a) trace += jtj[a * n + a];
  double mu = 1e-9 * std::max(trace / n, 1e-12);
  std::vector<double> dy;
  bool fits = false;
  for (int it = 0; it < 200 && !fits; ++it, mu *= 3.0) {
    std::vector<double> a = jtj;
    for (std::size_t k = 0; k < n; ++k) a[k * n + k] += mu;
    if (!solve_linear(a, jtr, dy)) continue;
    double big = 0;
    for (double v : dy) big = std::max(big, std::fabs(v));
    fits = big <= radius;
  }
  if (!fits) {
    double big = 0;
    for (double v : dy) big = std::max(big, std::fabs(v));
    for (double &v : dy) v *= big > 0 ? radius / big : 0.0;
  }
  for (std::size_t a = 0; a < n; ++a) dy[a] *= scale[a];
  return dy;
}

}  // namespace

LeastSquaresSolution minimise(const LeastSquaresProblem &p, std::vector<double> x, int max_evaluations,
                              const std::function<void(const std::string &)> &log_fn) {
  auto log = [&](const std::string &m) {
    if (log_fn) log_fn(m);
  };
  LeastSquaresSolution best;
  auto clamp = [&](std::vector<double> v) {
    for (std::size_t j = 0; j < p.n; ++j) v[j] = std::clamp(v[j], p.lo[j], p.hi[j]);
    return v;
  };
  x = clamp(x);
  std::vector<double> r = p.residuals(x);
  ++best.evaluations;
  best.x = x, best.r = r;
  if (p.done(r) || p.n == 0) return best;
  const std::size_t m = r.size();
  std::vector<std::vector<double>> J(m, std::vector<double>(p.n, 0.0));
  auto jacobian = [&]() {
    if (best.evaluations >= max_evaluations) return false;  // no step could follow
    if (p.jacobian_residuals) {                             // differences of the cheaper residuals, about x
      const std::vector<double> r0 = p.jacobian_residuals(x);
      ++best.jacobian_evaluations;
      for (std::size_t j = 0; j < p.n; ++j) {
        std::vector<double> xj = x;
        double h = p.fd_step[j];
        if (xj[j] + h > p.hi[j]) h = -h;
        xj[j] += h;
        const std::vector<double> rj = p.jacobian_residuals(xj);
        ++best.jacobian_evaluations;
        for (std::size_t i = 0; i < m; ++i) J[i][j] = (rj[i] - r0[i]) / h;
      }
      return false;
    }
    for (std::size_t j = 0; j < p.n && best.evaluations < max_evaluations; ++j) {
      std::vector<double> xj = x;
      double h = p.fd_step[j];
      if (xj[j] + h > p.hi[j]) h = -h;  // step back from an upper bound
      xj[j] += h;
      const std::vector<double> rj = p.residuals(xj);
      ++best.evaluations;
      for (std::size_t i = 0; i < m; ++i) J[i][j] = (rj[i] - r[i]) / h;
      // A point that meets the targets ends the search, whatever its norm against the best so far.
      if (p.done(rj)) {
        best.x = xj, best.r = rj;
        return true;
      }
      if (norm2(rj) < norm2(best.r)) best.x = xj, best.r = rj;
    }
    return false;
  };
  if (p.initial_jacobian.size() == m && p.initial_jacobian.front().size() == p.n) {
    J = p.initial_jacobian;
    char buf[96];
    std::snprintf(buf, sizeof buf, " (trust radius %.3g)", p.initial_radius);
    log(std::string("calibrate: Jacobian carried over from the previous phase") + buf);
  } else {
    log("calibrate: Jacobian by forward differences (" +
        std::to_string(p.n + (p.jacobian_residuals ? 1 : 0)) + (p.jacobian_residuals ? " cheaper" : "") +
        " evaluations)");
    if (jacobian()) {
      best.jacobian = J;
      return best;
    }
  }
  double radius = std::clamp(p.initial_radius, 2e-3, 1.0);
  int rejected = 0;
  while (best.evaluations < max_evaluations && radius > 1e-3) {
    std::vector<double> dx =
        lm_step(J, r, p.scale.size() == p.n ? p.scale : std::vector<double>(p.n, 1.0), radius);
    std::vector<double> xn = clamp(x);
    for (std::size_t j = 0; j < p.n; ++j) xn[j] = std::clamp(x[j] + dx[j], p.lo[j], p.hi[j]);
    for (std::size_t j = 0; j < p.n; ++j) dx[j] = xn[j] - x[j];
    double dd = 0;
    for (double v : dx) dd += v * v;
    if (dd == 0) break;  // pinned at the bounds
    // Predicted decrease, for the trust-region ratio.
    std::vector<double> pred(m);
    for (std::size_t i = 0; i < m; ++i) {
      pred[i] = r[i];
      for (std::size_t j = 0; j < p.n; ++j) pred[i] += J[i][j] * dx[j];
    }
    const std::vector<double> rn = p.residuals(xn);
    ++best.evaluations;
    if (p.done(rn)) {  // the targets are met: the search ends here even if |r| is not the smallest seen
      x = xn, r = rn;
      best.x = xn, best.r = rn;
      break;
    }
    // Broyden: J += (rn - r - J dx) dx^T / (dx^T dx).
    for (std::size_t i = 0; i < m; ++i) {
      const double miss = rn[i] - pred[i];
      for (std::size_t j = 0; j < p.n; ++j) J[i][j] += miss * dx[j] / dd;
    }
    const double actual = norm2(r) - norm2(rn), predicted = norm2(r) - norm2(pred);
    const double rho = predicted > 0 ? actual / predicted : -1;
    if (actual > 0) {
      x = xn, r = rn, rejected = 0;
      if (norm2(r) < norm2(best.r)) best.x = x, best.r = r;
      if (p.done(r)) break;
      if (rho > 0.5) radius = std::min(1.0, 2 * radius);
      if (rho < 0.25) radius *= 0.5;
    } else {
      radius *= 0.5;
      const int cost = p.jacobian_residuals ? 0 : static_cast<int>(p.n);
      if (++rejected == 2 && best.evaluations + cost < max_evaluations) {
        log("calibrate: two steps rejected; the Jacobian is measured again at the best point");
        rejected = 0;
        if (jacobian()) break;
      }
    }
  }
  best.jacobian = J;
  best.radius = radius;
  return best;
}

std::vector<std::vector<double>> linear_fit_slopes(const std::vector<std::vector<double>> &x,
                                                   const std::vector<std::vector<double>> &r) {
  const std::size_t np = x.size(), n = x.front().size(), m = r.front().size();
  std::vector<double> xm(n, 0.0), rm(m, 0.0);
  for (std::size_t p = 0; p < np; ++p) {
    for (std::size_t j = 0; j < n; ++j) xm[j] += x[p][j] / np;
    for (std::size_t i = 0; i < m; ++i) rm[i] += r[p][i] / np;
  }
  std::vector<double> a(n * n, 0.0);
  for (std::size_t p = 0; p < np; ++p)
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t k = 0; k < n; ++k) a[j * n + k] += (x[p][j] - xm[j]) * (x[p][k] - xm[k]);
  std::vector<std::vector<double>> slopes(m, std::vector<double>(n, 0.0));
  for (std::size_t i = 0; i < m; ++i) {
    std::vector<double> b(n, 0.0), out;
    for (std::size_t p = 0; p < np; ++p)
      for (std::size_t j = 0; j < n; ++j) b[j] += (x[p][j] - xm[j]) * (r[p][i] - rm[i]);
    if (solve_linear(a, b, out)) slopes[i] = out;
  }
  return slopes;
}

}  // namespace rockcreep::coupling
