#include "dem/creep_rates.h"

#include <cmath>

#include "analysis/creep.h"

namespace rockcreep::dem {

CreepRates creep_rates(const std::vector<HistorySample> &samples, int stage, double window_fraction) {
  std::vector<double> t, ea, el;
  for (const auto &h : samples) {
    if (h.stage != stage) continue;
    t.push_back(h.creep_time), ea.push_back(h.axial_strain), el.push_back(h.lateral_strain);
  }
  const analysis::CreepRates a = analysis::creep_rates(t, ea, el, window_fraction);
  CreepRates r;
  r.samples = a.samples;
  if (a.samples < 3) return r;
  r.min_axial = a.min_axial, r.secondary_axial = a.secondary_axial;
  r.min_lateral = a.min_lateral, r.secondary_lateral = a.secondary_lateral;
  return r;
}

std::vector<CrackGrowthPoint> crack_growth(const std::vector<HistorySample> &samples, int stage, double t_f,
                                           int n, std::int64_t *before_collapse) {
  std::vector<double> t, tensile, shear;
  for (const auto &h : samples) {
    if (h.stage != stage) continue;
    t.push_back(h.creep_time);
    tensile.push_back(static_cast<double>(h.cracks_tensile));
    shear.push_back(static_cast<double>(h.cracks_shear));
  }
  std::vector<CrackGrowthPoint> g;
  const auto gt = analysis::growth_at_fractions(t, tensile, t_f, n);
  const auto gs = analysis::growth_at_fractions(t, shear, t_f, n);
  for (std::size_t k = 0; k < gt.size(); ++k)
    g.push_back({gt[k].fraction, std::llround(gt[k].value), std::llround(gs[k].value)});
  if (before_collapse && !t.empty()) {
    *before_collapse = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] - t.front() < t_f)
        *before_collapse = std::llround(tensile[i] + shear[i] - tensile.front() - shear.front());
  }
  return g;
}

}  // namespace rockcreep::dem
