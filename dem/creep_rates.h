// Strain rates of a creep (hold) stage from its history samples, in creep time.
//
// Samples come at uneven creep times (the creep step grows and shrinks), so rates are least-squares
// slopes over a window rather than differences of neighbours:
//   - the derivative at sample i is the slope of strain vs creep time over the samples within
//     +- window_fraction x T of t_i (T: the hold's duration, or t_f when it failed);
//   - the minimum rate is the smallest such derivative with t_i in [0.1 T, 0.9 T];
//   - the secondary (steady-stage) rate is the slope of one straight-line fit over [T/3, 2T/3].
// Lateral rates use the magnitude of the lateral strain (it is negative while the specimen dilates).
#pragma once

#include <vector>

#include "dem/records.h"

namespace rockcreep::dem {

struct CreepRates {
  double min_axial = 0, secondary_axial = 0;      // 1/s
  double min_lateral = 0, secondary_lateral = 0;  // 1/s, of |lateral strain|
  int samples = 0;
};

CreepRates creep_rates(const std::vector<HistorySample> &samples, int stage, double window_fraction = 0.05);

// Crack growth of a hold stage that failed at creep time t_f (from the stage's start): for each fraction
// f = 0, 1/n, ..., 1 the cracks formed since the stage's first sample, as of its last sample at creep time
// <= f t_f. The collapse happens at t_f (creep time stands still while equilibrium is being lost), so the
// point f = 1 includes it; `before_collapse` receives the count of the last sample before t_f.
std::vector<CrackGrowthPoint> crack_growth(const std::vector<HistorySample> &samples, int stage, double t_f,
                                           int n = 20, std::int64_t *before_collapse = nullptr);

}  // namespace rockcreep::dem
