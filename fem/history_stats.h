// Creep-rate statistics of one hold stage, from its (time, strain) samples: the analysis layer's
// definitions (analysis/creep.h), shared by the 3D FEM and the 0-D driver and the same as the DEM's.
// Lateral rates are dilation rates, -d(lateral strain)/dt, positive for a dilating specimen.
#pragma once

#include <vector>

#include "analysis/creep.h"

namespace rockcreep::fem {

struct CreepRates {
  double min_axial = 0, secondary_axial = 0;
  double min_lateral = 0, secondary_lateral = 0;
};

inline CreepRates creep_rates(const std::vector<double> &t, const std::vector<double> &axial,
                              const std::vector<double> &lateral) {
  const analysis::CreepRates a = analysis::creep_rates(t, axial, lateral, 0.05);
  return {a.min_axial, a.secondary_axial, a.min_lateral, a.secondary_lateral};
}

}  // namespace rockcreep::fem
