#include "dem/creep_rates.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rockcreep::dem {

namespace {
double fit_slope(const std::vector<double> &t, const std::vector<double> &y, std::size_t a, std::size_t b) {
  const std::size_t n = b - a;
  if (n < 2) return std::numeric_limits<double>::quiet_NaN();
  double mt = 0, my = 0;
  for (std::size_t i = a; i < b; ++i) mt += t[i], my += y[i];
  mt /= n, my /= n;
  double sty = 0, stt = 0;
  for (std::size_t i = a; i < b; ++i) sty += (t[i] - mt) * (y[i] - my), stt += (t[i] - mt) * (t[i] - mt);
  return stt > 0 ? sty / stt : std::numeric_limits<double>::quiet_NaN();
}

void rates(const std::vector<double> &t, const std::vector<double> &y, double T, double w, double &min_rate,
           double &secondary) {
  const std::size_t n = t.size();
  min_rate = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    if (t[i] < 0.1 * T || t[i] > 0.9 * T) continue;
    const auto lo = std::lower_bound(t.begin(), t.end(), t[i] - w * T) - t.begin();
    const auto hi = std::upper_bound(t.begin(), t.end(), t[i] + w * T) - t.begin();
    const double s = fit_slope(t, y, lo, hi);
    if (std::isfinite(s)) min_rate = std::min(min_rate, s);
  }
  if (!std::isfinite(min_rate)) min_rate = 0;
  const auto a = std::lower_bound(t.begin(), t.end(), T / 3) - t.begin();
  const auto b = std::upper_bound(t.begin(), t.end(), 2 * T / 3) - t.begin();
  secondary = fit_slope(t, y, a, b);
  if (!std::isfinite(secondary)) secondary = 0;
}
}  // namespace

CreepRates creep_rates(const std::vector<HistorySample> &samples, int stage, double window_fraction) {
  CreepRates r;
  std::vector<double> t, ea, el;
  double t0 = 0;
  bool first = true;
  for (const auto &h : samples) {
    if (h.stage != stage) continue;
    if (first) t0 = h.creep_time, first = false;
    const double tc = h.creep_time - t0;
    if (!t.empty() && tc <= t.back()) {  // several samples at one creep time: keep the last
      ea.back() = h.axial_strain, el.back() = std::fabs(h.lateral_strain);
      continue;
    }
    t.push_back(tc), ea.push_back(h.axial_strain), el.push_back(std::fabs(h.lateral_strain));
  }
  r.samples = static_cast<int>(t.size());
  if (t.size() < 3) return r;
  const double T = t.back();
  rates(t, ea, T, window_fraction, r.min_axial, r.secondary_axial);
  rates(t, el, T, window_fraction, r.min_lateral, r.secondary_lateral);
  return r;
}

std::vector<CrackGrowthPoint> crack_growth(const std::vector<HistorySample> &samples, int stage, double t_f,
                                           int n, std::int64_t *before_collapse) {
  std::vector<const HistorySample *> s;
  for (const auto &h : samples)
    if (h.stage == stage) s.push_back(&h);
  std::vector<CrackGrowthPoint> g;
  if (s.empty() || !(t_f > 0) || n < 1) return g;
  const HistorySample &first = *s.front();
  const double t0 = first.creep_time;
  std::size_t i = 0;  // samples are in time order
  for (int k = 0; k <= n; ++k) {
    const double f = static_cast<double>(k) / n;
    const double t = k == n ? std::numeric_limits<double>::infinity() : f * t_f;
    while (i + 1 < s.size() && s[i + 1]->creep_time - t0 <= t) ++i;
    g.push_back({f, s[i]->cracks_tensile - first.cracks_tensile, s[i]->cracks_shear - first.cracks_shear});
  }
  if (before_collapse) {
    *before_collapse = 0;
    for (const auto *h : s)
      if (h->creep_time - t0 < t_f)
        *before_collapse =
            (h->cracks_tensile + h->cracks_shear) - (first.cracks_tensile + first.cracks_shear);
  }
  return g;
}

}  // namespace rockcreep::dem
