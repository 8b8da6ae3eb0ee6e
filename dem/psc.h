// Parallel-bonded stress corrosion (PSC; Potyondy 2007, seed Section 2.2 and Eq. 5).
//
// Each parallel bond loses diameter at a rate set by the largest tensile stress on its periphery:
//     dD/dt = -beta1 exp(beta2 sigma/sigma_c)   for sigma_a <= sigma < sigma_c,
//     dD/dt = 0                                 for sigma < sigma_a,
// and sigma >= sigma_c breaks it (the ordinary strength check). With the radius Rbar = D/2 the radius
// rate is half of that. Over a creep step dt the bond's stress is held fixed, so the new radius is
//     Rbar' = Rbar - 1/2 beta1 exp(beta2 sigma/sigma_c) dt,
// and the stored forces are scaled by (Rbar'/Rbar)^2 and the moments by (Rbar'/Rbar)^4 (the force part
// of the stress stays as it was; the section and its stiffness shrink, so load moves to the neighbours at
// the next equilibration). A bond whose radius falls below min_radius_fraction of its original breaks
// in tension. This component only changes bond radii and stored forces; it never runs the force loop.
#pragma once

#include "dem/contact_law.h"

namespace rockcreep::dem {

// sigma_c in the exponent is the bond's own tensile strength where it carries one (strength scatter), as
// Itasca's psc.fis does; tensile_strength and shear_strength here stand for bonds that carry none.
struct PscParams {
  double beta1 = 8e-15;             // m/s, rate constant of diameter loss
  double beta2 = 18.5;              // -, stress sensitivity
  double activation_stress = 10e6;  // Pa, sigma_a: no corrosion below
  double tensile_strength = 55e6;   // Pa, sigma_c of a bond without its own
  double shear_strength = 30e6;     // Pa, cohesion c of a bond without its own
  double friction_tan = 0;          // tan(phi) of the bond shear strength c - sigma tan(phi)
  double min_radius_fraction = 0.01;
};

// The strengths of bond s (its own, or the parameters').
inline BondStrength psc_strength(const PscParams &p, const BondState &s) {
  return bond_strength(s, p.tensile_strength, p.shear_strength);
}

// Radius loss rate (m/s, >= 0) of a bond of tensile strength sigma_c at peripheral tensile stress sigma.
inline double psc_radius_rate(const PscParams &p, double sigma, double sigma_c) {
  if (sigma < p.activation_stress || sigma >= sigma_c) return 0.0;
  return 0.5 * p.beta1 * std::exp(p.beta2 * sigma / sigma_c);
}
inline double psc_radius_rate(const PscParams &p, double sigma) {
  return psc_radius_rate(p, sigma, p.tensile_strength);
}
// ... of bond s at its present stress.
inline double psc_radius_rate(const PscParams &p, const BondState &s) {
  return psc_radius_rate(p, bond_stress(s).sigma, psc_strength(p, s).tensile);
}

// Is the bond corroding (sigma_a <= sigma < sigma_c)?
inline bool psc_active(const PscParams &p, const BondState &s) {
  const double sigma = bond_stress(s).sigma;
  return sigma >= p.activation_stress && sigma < psc_strength(p, s).tensile;
}

// Estimated time to failure of one bond: its radius shrinks at the current rate, with its forces and
// moments held fixed, until its peripheral stresses meet sigma_c or tau_c (or the radius reaches the
// minimum fraction). Infinite for an inactive bond.
double psc_time_to_failure(const PscParams &p, const BondState &s);

enum class PscOutcome { Intact, Broken };

// The stress path of a bond within a creep step, for schemes that do not hold the stress fixed: as the
// section shrinks the bond sheds load to its neighbours, which return part of it, so its stress grows as
//     sigma(R) = sigma_n (R / R_n)^(-2 gamma),   0 <= gamma <= 1
// (gamma = 0: the bond's elongation is held by its neighbours and its stress stays; 1: its force is held
// and its stress grows as 1/area). gamma is what the bond's last creep step showed: its stress went from
// creep_sigma to sigma_n while its area went from pi creep_radius^2 to pi R_n^2 (0 where it did not corrode
// then, or its stress fell). Neighbours breaking in between show as load shed onto it too.
double psc_stress_exponent(const BondState &s, double sigma_now);

// Radius loss of a bond over dt along that path: the rate grows exponentially with the radius lost,
// integrated exactly over four pieces on each of which that growth is taken constant (psc.cc). Like
// psc_corrode it scales forces by (R'/R)^2 and moments by (R'/R)^4; it records creep_sigma and
// creep_radius. Returns Broken below the minimum radius fraction.
PscOutcome psc_corrode_along_path(const PscParams &p, BondState &s, double dt);
// The time for the bond to lose `loss` of its radius along that path (as above).
double psc_time_along_path(const PscParams &p, const BondState &s, double loss);

// Corrodes one bond over dt at its present stress (held fixed), scaling its forces and moments.
// Returns Broken when the radius falls below the minimum fraction of its original.
PscOutcome psc_corrode(const PscParams &p, BondState &s, double dt);

// Time for a bond (of the parameters' sigma_c) at constant stress sigma to corrode from radius r0 to r1
// (exact under fixed stress).
inline double psc_time_between(const PscParams &p, double sigma, double r0, double r1) {
  const double rate = psc_radius_rate(p, sigma);
  return rate > 0.0 ? (r0 - r1) / rate : 1e300;
}

}  // namespace rockcreep::dem
