#include "analysis/stages.h"

#include <stdexcept>

namespace rockcreep::analysis {

void History::check() const {
  const std::size_t n = time.size();
  auto same = [n](const char *name, std::size_t m, bool optional) {
    if (m != n && !(optional && m == 0))
      throw std::invalid_argument(std::string("history: column '") + name + "' has " + std::to_string(m) +
                                  " rows, time has " + std::to_string(n));
  };
  same("stage", stage.size(), false);
  same("axial_stress", axial_stress.size(), false);
  same("confining_stress", confining_stress.size(), false);
  same("axial_strain", axial_strain.size(), false);
  same("lateral_strain", lateral_strain.size(), false);
  same("volumetric_strain", volumetric_strain.size(), false);
  same("damage", damage.size(), true);
}

namespace {

struct Range {
  std::size_t first = 0, last = 0;  // [first, last)
};

Range stage_range(const History &h, int stage) {
  Range r;
  std::size_t i = 0;
  while (i < h.size() && h.stage[i] != stage) ++i;
  r.first = r.last = i;
  while (r.last < h.size() && h.stage[r.last] == stage) ++r.last;
  return r;
}

std::vector<double> slice(const std::vector<double> &v, Range r) {
  return std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(r.first),
                             v.begin() + static_cast<std::ptrdiff_t>(r.last));
}

}  // namespace

double time_to_failure(const History &h, int stage) {
  const Range r = stage_range(h, stage);
  if (r.last == r.first) return -1;
  return h.time[r.last - 1] - h.time[r.first];
}

History before_collapse(const History &h, int stage, double t_f) {
  const Range r = stage_range(h, stage);
  if (r.last == r.first || !(t_f > 0)) return h;
  const double limit = h.time[r.first] + t_f * (1 - 1e-9);
  std::size_t keep = r.first;
  while (keep < r.last && h.time[keep] < limit) ++keep;
  if (keep == r.first) return h;
  History out = h;
  const auto a = static_cast<std::ptrdiff_t>(keep), b = static_cast<std::ptrdiff_t>(r.last);
  for (auto *v : {&out.time, &out.axial_stress, &out.confining_stress, &out.axial_strain, &out.lateral_strain,
                  &out.volumetric_strain})
    v->erase(v->begin() + a, v->begin() + b);
  if (!out.damage.empty()) out.damage.erase(out.damage.begin() + a, out.damage.begin() + b);
  out.stage.erase(out.stage.begin() + a, out.stage.begin() + b);
  return out;
}

std::vector<StageSummary> summarize_stages(const History &h, const std::vector<StageInfo> &stages,
                                           int failed_stage, double t_f) {
  h.check();
  std::vector<StageSummary> out;
  for (std::size_t k = 0; k < stages.size(); ++k) {
    const int index = static_cast<int>(k);
    const Range r = stage_range(h, index);
    if (r.last == r.first) continue;
    StageSummary s;
    s.index = index;
    s.name = stages[k].name;
    s.kind = stages[k].kind;
    s.hold = stages[k].hold;
    s.samples = static_cast<int>(r.last - r.first);
    const std::size_t a = r.first, b = r.last - 1;
    s.start_time = h.time[a], s.end_time = h.time[b];
    s.axial_stress_start = h.axial_stress[a], s.axial_stress_end = h.axial_stress[b];
    s.confining_stress_end = h.confining_stress[b];
    s.axial_strain_start = h.axial_strain[a], s.axial_strain_end = h.axial_strain[b];
    s.lateral_strain_start = h.lateral_strain[a], s.lateral_strain_end = h.lateral_strain[b];
    s.volumetric_strain_start = h.volumetric_strain[a], s.volumetric_strain_end = h.volumetric_strain[b];
    if (!h.damage.empty()) s.damage_start = h.damage[a], s.damage_end = h.damage[b];
    if (s.hold) {
      const std::vector<double> t = slice(h.time, r);
      s.failed = index == failed_stage;
      if (s.failed) s.time_to_failure = t_f > 0 ? t_f : time_to_failure(h, index);
      s.rates = creep_rates(t, slice(h.axial_strain, r), slice(h.lateral_strain, r),
                            s.failed ? s.time_to_failure : -1, 0.05);
      s.turning = volumetric_turning_point(t, slice(h.volumetric_strain, r));
      if (s.failed && !h.damage.empty())
        s.damage_growth = growth_at_fractions(t, slice(h.damage, r), s.time_to_failure, 20);
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace rockcreep::analysis
