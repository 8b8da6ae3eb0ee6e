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

double psc_stress_exponent(const BondState &s, double sigma_now) {
  if (s.creep_sigma <= 0.0 || s.creep_radius <= s.radius || sigma_now <= s.creep_sigma) return 0.0;
  const double area_log = 2.0 * std::log(s.radius / s.creep_radius);  // < 0
  return std::clamp(-std::log(sigma_now / s.creep_sigma) / area_log, 0.0, 1.0);
}

namespace {
// The bond's new radius r_new: below the floor it breaks; else its forces scale by (r_new/R)^2 and its
// moments by (r_new/R)^4.
PscOutcome shrink_to(const PscParams &p, BondState &s, double r_new) {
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

// The path through radius r: the radius rate there and its growth per unit of radius lost,
// k = d ln(rate) / d(-R) = beta2 d(sigma/sigma_c)/d(-R), so that near r rate(R) ~ rate exp(k (r - R)).
// The stress is capped at sigma_c, where the rate stops growing.
struct PathPoint {
  double rate, k;
};
PathPoint path_point(const PscParams &p, double sigma_n, double r_n, double gamma, double sigma_c, double r) {
  const double u = (gamma > 0.0 ? sigma_n * std::pow(r / r_n, -2.0 * gamma) : sigma_n) / sigma_c;
  if (u >= 1.0) return {0.5 * p.beta1 * std::exp(p.beta2), 0.0};
  return {0.5 * p.beta1 * std::exp(p.beta2 * u), p.beta2 * u * 2.0 * gamma / r};
}

// Along the path the rate grows exponentially with the radius lost: over a piece on which k is taken
// constant, dx/dt = rate exp(k x) integrates exactly to t(x) = (1 - exp(-k x)) / (k rate) and
// x(t) = -ln(1 - k rate t) / k (which has no solution past t = 1 / (k rate): the radius runs out). The
// path is taken in kPathPieces such pieces, k and the rate renewed at the start of each.
constexpr int kPathPieces = 4;

double path_time(const PscParams &p, double sigma_n, double r_n, double gamma, double sigma_c, double loss) {
  double t = 0.0, r = r_n;
  const double dx = loss / kPathPieces;
  for (int i = 0; i < kPathPieces; ++i) {
    const PathPoint q = path_point(p, sigma_n, r_n, gamma, sigma_c, r);
    const double kx = q.k * dx;
    t += kx > 1e-12 ? -std::expm1(-kx) / (q.k * q.rate) : dx / q.rate;
    r -= dx;
  }
  return t;
}

// The radius after time dt along the path from r_n (0 if it runs out).
double path_radius(const PscParams &p, double sigma_n, double r_n, double gamma, double sigma_c, double dt) {
  double r = r_n;
  const double h = dt / kPathPieces;
  for (int i = 0; i < kPathPieces && r > 0.0; ++i) {
    const PathPoint q = path_point(p, sigma_n, r_n, gamma, sigma_c, r);
    const double krh = q.k * q.rate * h;
    if (krh >= 1.0) return 0.0;
    r -= krh > 1e-12 ? -std::log1p(-krh) / q.k : q.rate * h;
  }
  return std::max(r, 0.0);
}

}  // namespace

double psc_time_along_path(const PscParams &p, const BondState &s, double loss) {
  const double sigma = bond_stress(s).sigma, sigma_c = psc_strength(p, s).tensile;
  if (sigma < p.activation_stress || sigma >= sigma_c) return std::numeric_limits<double>::infinity();
  return path_time(p, sigma, s.radius, psc_stress_exponent(s, sigma), sigma_c, loss);
}

PscOutcome psc_corrode_along_path(const PscParams &p, BondState &s, double dt) {
  const double sigma = bond_stress(s).sigma, sigma_c = psc_strength(p, s).tensile;
  if (sigma < p.activation_stress || sigma >= sigma_c || dt <= 0.0) {
    s.creep_sigma = s.creep_radius = 0.0;
    return PscOutcome::Intact;
  }
  const double gamma = psc_stress_exponent(s, sigma);
  const double r_new = path_radius(p, sigma, s.radius, gamma, sigma_c, dt);
  s.creep_sigma = sigma;
  s.creep_radius = s.radius;
  return shrink_to(p, s, r_new);
}

PscOutcome psc_corrode(const PscParams &p, BondState &s, double dt) {
  const double rate = psc_radius_rate(p, s);
  if (rate <= 0.0 || dt <= 0.0) return PscOutcome::Intact;
  return shrink_to(p, s, s.radius - rate * dt);
}

}  // namespace rockcreep::dem
