#include "dem/psc.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rockcreep::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;

// Peripheral stresses of the bond at radius r with its forces and moments held fixed (seed Eq. 2).
BondStress stress_at_radius(const BondState &s, double r) {
  const double a = kPi * r * r, i = 0.25 * kPi * r * r * r * r, j = 2.0 * i;
  BondStress st;
  st.sigma = s.normal_force / a + norm(s.bend_moment) * r / i;
  st.tau = norm(s.shear_force) / a + std::fabs(s.twist_moment) * r / j;
  return st;
}

// Does the bond meet its tensile or its (friction-dependent) shear strength at radius r?
bool fails_at(const PscParams &p, const BondState &s, double r) {
  const BondStress st = stress_at_radius(s, r);
  const BondStrength b = psc_strength(p, s);
  return st.sigma >= b.tensile ||
         st.tau >= bond_shear_strength(b, p.friction_tan, s.normal_force / (kPi * r * r));
}
}  // namespace

double psc_time_to_failure(const PscParams &p, const BondState &s) {
  const double rate = psc_radius_rate(p, s);
  if (rate <= 0.0) return std::numeric_limits<double>::infinity();
  const double r_floor = p.min_radius_fraction * s.radius0;
  if (s.radius <= r_floor) return 0.0;
  // The radius at which the fixed loads meet a strength: bisection between the floor and the present
  // radius (the stresses grow as the section shrinks, for tension, moments and shear alike).
  double lo = r_floor, hi = s.radius;
  if (!fails_at(p, s, lo)) {
    hi = lo;  // never fails on the way down: it breaks at the floor
  } else {
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (fails_at(p, s, mid))
        lo = mid;
      else
        hi = mid;
    }
  }
  // hi: the largest radius found that does not fail, ~ the failure radius.
  return std::max(0.0, (s.radius - hi) / rate);
}

PscOutcome psc_corrode(const PscParams &p, BondState &s, double dt) {
  const double rate = psc_radius_rate(p, s);
  if (rate <= 0.0 || dt <= 0.0) return PscOutcome::Intact;
  const double r_new = s.radius - rate * dt;
  if (r_new < p.min_radius_fraction * s.radius0) {
    s.radius = std::max(r_new, 0.0);
    return PscOutcome::Broken;
  }
  const double q = r_new / s.radius, q2 = q * q, q4 = q2 * q2;
  s.radius = r_new;
  s.normal_force *= q2;
  s.shear_force *= q2;
  s.twist_moment *= q4;
  s.bend_moment *= q4;
  return PscOutcome::Intact;
}

}  // namespace rockcreep::dem
