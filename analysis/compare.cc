#include "analysis/compare.h"

#include <algorithm>
#include <cmath>

namespace rockcreep::analysis {

HoldSeries hold_series(const History &h, int stage) {
  HoldSeries s;
  std::size_t first = h.size();
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (h.stage[i] != stage) continue;
    if (first == h.size()) first = i;
    const double t = h.time[i] - h.time[first];
    if (!s.t.empty() && !(t > s.t.back())) continue;
    s.t.push_back(t);
    s.axial.push_back(h.axial_strain[i] - h.axial_strain[first]);
    s.dilation.push_back(-(h.lateral_strain[i] - h.lateral_strain[first]));
    s.volumetric.push_back(h.volumetric_strain[i]);
    s.damage.push_back(h.damage.empty() ? 0 : h.damage[i] - h.damage[first]);
  }
  return s;
}

namespace {

double at(const std::vector<double> &t, const std::vector<double> &y, double x) {
  if (t.empty()) return 0;
  if (x <= t.front()) return y.front();
  if (x >= t.back()) return y.back();
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), x) - t.begin());
  return y[i - 1] + (x - t[i - 1]) / (t[i] - t[i - 1]) * (y[i] - y[i - 1]);
}

}  // namespace

HoldComparison compare_holds(const History &a, const History &b, int stage, double t_f_a, double t_f_b) {
  a.check();
  b.check();
  HoldComparison c;
  c.stage = stage;
  const HoldSeries ha = hold_series(a, stage), hb = hold_series(b, stage);
  if (ha.t.size() < 2 || hb.t.size() < 2) return c;
  c.failed_a = t_f_a > 0, c.failed_b = t_f_b > 0;
  c.t_f_a = c.failed_a ? t_f_a : -1, c.t_f_b = c.failed_b ? t_f_b : -1;
  c.duration_a = c.failed_a ? t_f_a : ha.t.back();
  c.duration_b = c.failed_b ? t_f_b : hb.t.back();
  std::vector<double> lat_a(ha.dilation.size()), lat_b(hb.dilation.size());
  for (std::size_t i = 0; i < lat_a.size(); ++i) lat_a[i] = -ha.dilation[i];
  for (std::size_t i = 0; i < lat_b.size(); ++i) lat_b[i] = -hb.dilation[i];
  c.rates_a = creep_rates(ha.t, ha.axial, lat_a, c.t_f_a, 0.05);
  c.rates_b = creep_rates(hb.t, hb.axial, lat_b, c.t_f_b, 0.05);
  const double floor = 1e-12;
  double sa = 0, sl = 0;
  for (int k = 1; k <= 9; ++k) {
    const double f = 0.1 * k;
    const double la = std::log(std::max(at(hb.t, hb.axial, f * c.duration_b), floor) /
                               std::max(at(ha.t, ha.axial, f * c.duration_a), floor));
    const double ll = std::log(std::max(at(hb.t, hb.dilation, f * c.duration_b), floor) /
                               std::max(at(ha.t, ha.dilation, f * c.duration_a), floor));
    sa += la * la, sl += ll * ll;
  }
  c.rms_log_axial = std::sqrt(sa / 9), c.rms_log_lateral = std::sqrt(sl / 9);
  c.turning_a = volumetric_turning_point(ha.t, ha.volumetric);
  c.turning_b = volumetric_turning_point(hb.t, hb.volumetric);
  for (int k = 0; k <= 20; ++k) {
    const double f = 0.05 * k;
    c.fractions.push_back(f);
    c.damage_a.push_back(at(ha.t, ha.damage, f * c.duration_a));
    c.damage_b.push_back(at(hb.t, hb.damage, f * c.duration_b));
  }
  return c;
}

}  // namespace rockcreep::analysis
