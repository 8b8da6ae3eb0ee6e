#include "analysis/creep.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "analysis/line_fit.h"

namespace rockcreep::analysis {

namespace {

// Distinct times (the last sample of each run of equal times), with the matching values.
struct Series {
  std::vector<double> t, a, l;
};
Series distinct(const std::vector<double> &t, const std::vector<double> &a, const std::vector<double> &l) {
  if (a.size() != t.size() || l.size() != t.size())
    throw std::invalid_argument("creep_rates: time, axial and lateral differ in length");
  Series s;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!s.t.empty() && !(t[i] > s.t.back())) {
      if (t[i] < s.t.back()) throw std::invalid_argument("creep_rates: time decreases");
      s.a.back() = a[i], s.l.back() = -l[i];
      continue;
    }
    s.t.push_back(t[i]), s.a.push_back(a[i]), s.l.push_back(-l[i]);
  }
  return s;
}

double interpolate(const std::vector<double> &t, const std::vector<double> &y, double tau) {
  const auto it = std::lower_bound(t.begin(), t.end(), tau);
  if (it == t.begin()) return y.front();
  if (it == t.end()) return y.back();
  const std::size_t i = static_cast<std::size_t>(it - t.begin());
  const double w = (tau - t[i - 1]) / (t[i] - t[i - 1]);
  return y[i - 1] + w * (y[i] - y[i - 1]);
}

double secondary(const std::vector<double> &t, const std::vector<double> &y, double T) {
  const auto a = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), T / 3) - t.begin());
  const auto b = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), 2 * T / 3) - t.begin());
  const LineFit f = fit_line(t, y, a, b);
  if (f.ok) return f.slope;
  return (interpolate(t, y, 2 * T / 3) - interpolate(t, y, T / 3)) / (T / 3);
}

}  // namespace

std::vector<double> local_rates(const std::vector<double> &t, const std::vector<double> &y, double T,
                                double window_fraction) {
  const std::size_t n = t.size();
  if (y.size() != n) throw std::invalid_argument("local_rates: t and y differ in length");
  std::vector<double> r(n, 0.0);
  if (n < 2) return r;
  // The line fit of each window from running sums: the windows [lo, hi) only move forward, so a sample
  // enters and leaves the sums once. The values are shifted by (c, d), the window's first sample when
  // the sums were last taken afresh; they are taken afresh once the window has left all of those
  // samples behind, so the shift stays within about a window's width of the window and the centred
  // sums below lose little to cancellation.
  std::size_t lo = 0, hi = 0, fresh_end = 0;
  double c = 0, d = 0, s0 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  auto add = [&](std::size_t k, double sign) {
    const double dx = t[k] - c, dy = y[k] - d;
    s0 += sign, sx += sign * dx, sy += sign * dy, sxx += sign * dx * dx, sxy += sign * dx * dy;
  };
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t wlo = static_cast<std::size_t>(
        std::lower_bound(t.begin(), t.end(), t[i] - window_fraction * T) - t.begin());
    std::size_t whi = static_cast<std::size_t>(
        std::upper_bound(t.begin(), t.end(), t[i] + window_fraction * T) - t.begin());
    wlo = std::min(wlo, i > 0 ? i - 1 : 0);
    whi = std::max(whi, std::min(n, i + 2));
    if (i == 0 || wlo >= fresh_end) {
      c = t[wlo], d = y[wlo];
      s0 = sx = sy = sxx = sxy = 0;
      for (std::size_t k = wlo; k < whi; ++k) add(k, 1.0);
      lo = wlo, hi = fresh_end = whi;
    } else {
      for (; hi < whi; ++hi) add(hi, 1.0);
      for (; lo < wlo; ++lo) add(lo, -1.0);
    }
    const double vxx = sxx - sx * sx / s0, vxy = sxy - sx * sy / s0;
    r[i] = vxx > 1e-12 * sxx ? vxy / vxx : 0.0;  // (no spread in t: rounding leaves vxx a residue)
  }
  return r;
}

CreepRates creep_rates(const std::vector<double> &t, const std::vector<double> &axial,
                       const std::vector<double> &lateral, double t_f, double window_fraction) {
  const Series s = distinct(t, axial, lateral);
  CreepRates r;
  r.samples = static_cast<int>(s.t.size());
  if (s.t.size() < 2) return r;
  const double t0 = s.t.front();
  std::vector<double> tau(s.t.size());
  for (std::size_t i = 0; i < tau.size(); ++i) tau[i] = s.t[i] - t0;
  const double T = t_f > 0 ? t_f : tau.back();
  if (!(T > 0)) return r;
  const std::vector<double> ra = local_rates(tau, s.a, T, window_fraction);
  const std::vector<double> rl = local_rates(tau, s.l, T, window_fraction);
  double min_a = std::numeric_limits<double>::infinity(), min_l = min_a;
  for (std::size_t i = 0; i < tau.size(); ++i) {
    if (tau[i] < 0.1 * T || tau[i] > 0.9 * T) continue;
    if (ra[i] < min_a) min_a = ra[i], r.time_of_min_axial = tau[i];
    min_l = std::min(min_l, rl[i]);
  }
  r.secondary_axial = secondary(tau, s.a, T);
  r.secondary_lateral = secondary(tau, s.l, T);
  // No sample inside [0.1 T, 0.9 T] (a few long steps of slow, steady creep): the secondary rate is the
  // best estimate of the minimum.
  r.min_axial = std::isfinite(min_a) ? min_a : r.secondary_axial;
  r.min_lateral = std::isfinite(min_l) ? min_l : r.secondary_lateral;
  return r;
}

CreepRates creep_rates(const std::vector<double> &t, const std::vector<double> &axial,
                       const std::vector<double> &lateral, double window_fraction) {
  return creep_rates(t, axial, lateral, -1, window_fraction);
}

std::vector<GrowthPoint> growth_at_fractions(const std::vector<double> &t, const std::vector<double> &y,
                                             double t_f, int n) {
  if (y.size() != t.size()) throw std::invalid_argument("growth_at_fractions: t and y differ in length");
  std::vector<GrowthPoint> g;
  if (t.empty() || !(t_f > 0) || n < 1) return g;
  const double t0 = t.front(), y0 = y.front();
  std::size_t i = 0;
  for (int k = 0; k <= n; ++k) {
    const double f = static_cast<double>(k) / n;
    const double limit = k == n ? std::numeric_limits<double>::infinity() : f * t_f;
    while (i + 1 < t.size() && t[i + 1] - t0 <= limit) ++i;
    g.push_back({f, y[i] - y0});
  }
  return g;
}

TurningPoint volumetric_turning_point(const std::vector<double> &t, const std::vector<double> &volumetric,
                                      double tolerance) {
  if (volumetric.size() != t.size())
    throw std::invalid_argument("volumetric_turning_point: t and volumetric differ in length");
  TurningPoint p;
  if (t.size() < 2) return p;
  const auto it = std::max_element(volumetric.begin(), volumetric.end());
  const std::size_t i = static_cast<std::size_t>(it - volumetric.begin());
  p.dilation_after = *it - volumetric.back();
  if (i + 1 >= t.size() || !(p.dilation_after > tolerance)) return p;
  p.found = true;
  p.time = t[i] - t.front();
  p.volumetric_strain = *it;
  return p;
}

}  // namespace rockcreep::analysis
