// Strain rates and crack growth of a creep (hold) stage from the DEM's history samples, in creep time:
// the analysis layer's definitions (analysis/creep.h) applied to the samples of one stage. Lateral rates
// are dilation rates, -d(lateral strain)/dt.
#pragma once

#include <vector>

#include "dem/records.h"

namespace rockcreep::dem {

struct CreepRates {
  double min_axial = 0, secondary_axial = 0;      // 1/s
  double min_lateral = 0, secondary_lateral = 0;  // 1/s, dilation positive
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
