// Creep-rate statistics of one hold stage, from its (time, strain) samples. Shared by the 3D FEM and the
// 0-D driver so that both report the same numbers.
//   minimum rate:   smallest rate between consecutive samples over the steps that end after the first 10%
//                   of the hold;
//   secondary rate: least-squares slope of strain against time over the middle third of the hold (the
//                   hold ends at failure when it fails); with fewer than two samples there (a few long
//                   steps of slow, steady creep), the slope between the strains interpolated linearly at
//                   1/3 and 2/3 of the hold.
// Lateral rates are reported as dilation rates, -d(lateral strain)/dt, positive for a dilating specimen.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace rockcreep::fem {

struct CreepRates {
  double min_axial = 0, secondary_axial = 0;
  double min_lateral = 0, secondary_lateral = 0;
};

inline CreepRates creep_rates(const std::vector<double> &t, const std::vector<double> &axial,
                              const std::vector<double> &lateral) {
  CreepRates r;
  const std::size_t n = t.size();
  if (n < 2) return r;
  const double t0 = t.front(), T = t.back() - t.front();
  if (!(T > 0)) return r;
  double min_a = std::numeric_limits<double>::infinity(), min_l = min_a;
  for (std::size_t i = 1; i < n; ++i) {
    if (t[i] - t0 <= 0.1 * T || t[i] <= t[i - 1]) continue;
    const double dt = t[i] - t[i - 1];
    min_a = std::min(min_a, (axial[i] - axial[i - 1]) / dt);
    min_l = std::min(min_l, -(lateral[i] - lateral[i - 1]) / dt);
  }
  r.min_axial = std::isfinite(min_a) ? min_a : 0;
  r.min_lateral = std::isfinite(min_l) ? min_l : 0;
  auto at = [&](const std::vector<double> &y, double tau) {
    std::size_t i = 1;
    while (i < n - 1 && t[i] - t0 < tau) ++i;
    const double w = t[i] > t[i - 1] ? (tau - (t[i - 1] - t0)) / (t[i] - t[i - 1]) : 1;
    return y[i - 1] + w * (y[i] - y[i - 1]);
  };
  auto slope = [&](const std::vector<double> &y, double sign) {
    double st = 0, sy = 0, stt = 0, sty = 0;
    int m = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double tau = t[i] - t0;
      if (tau < T / 3 || tau > 2 * T / 3) continue;
      st += tau, sy += sign * y[i], stt += tau * tau, sty += tau * sign * y[i];
      ++m;
    }
    const double d = m * stt - st * st;
    if (m >= 2 && d > 0) return (m * sty - st * sy) / d;
    return sign * (at(y, 2 * T / 3) - at(y, T / 3)) / (T / 3);
  };
  r.secondary_axial = slope(axial, 1);
  r.secondary_lateral = slope(lateral, -1);
  return r;
}

}  // namespace rockcreep::fem
