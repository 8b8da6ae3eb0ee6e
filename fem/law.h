// The viscoplastic-damage constitutive law of the FEM (equations in fem/LAW.md).
// Continuum sign convention inside (tension positive); rock-mechanics signs only in what a user sees.
// The law is a value class with const methods (step-42 `ConstitutiveLaw` style): the 3D FEM calls
// update() at each quadrature point, the 0-D driver calls rates(); both evaluate the same functions.
#pragma once

#include <deal.II/base/symmetric_tensor.h>

#include "fem/config.h"

namespace rockcreep::fem {

using Strain = dealii::SymmetricTensor<2, 3>;
using Stress = dealii::SymmetricTensor<2, 3>;
using Tangent = dealii::SymmetricTensor<4, 3>;  // minor symmetries only; not major-symmetric in general

// Internal variables of one material point (step-18 `PointHistory`), and the rates of the law at that
// state (its effective stress at the end of the step that made it): what the trapezoidal step of the next
// step starts from (fem/LAW.md §3a). The backward-Euler step fills them in but does not read them.
struct LawState {
  Strain viscoplastic_strain;                  // secondary + tertiary inelastic strain, -
  Strain primary_strain;                       // Kelvin (primary, recoverable) strain, deviatoric, -
  double damage = 0;                           // D in [0, critical_damage]
  double accumulated_viscoplastic_strain = 0;  // sum of the viscoplastic multiplier, -
  Strain viscoplastic_rate;                    // d viscoplastic_strain / dt, 1/s
  Strain primary_rate;                         // d primary_strain / dt, 1/s
  double multiplier_rate = 0;                  // phi(s), d accumulated_viscoplastic_strain / dt, 1/s
  double damage_drive = 0;                     // B(s + drive offset), 1/s (dD/dt = B / (1 - D)^k)
};

// What one step of the law returns.
struct LawUpdate {
  Stress stress;                      // nominal Cauchy stress, Pa (tension positive)
  Tangent tangent;                    // d stress / d strain, Pa (consistent with the discrete update)
  LawState state;                     // internal variables at the end of the step
  double equivalent_stress = 0;       // s of the effective stress at the end of the step, Pa
  double viscoplastic_increment = 0;  // Delta gamma, -
  double primary_increment = 0;       // equivalent norm sqrt(2/3) |Delta eps_k|, -
  double damage_increment = 0;        // Delta D, -
  bool failed = false;                // D reached critical_damage in this step
  bool converged = true;              // the scalar return map converged
  bool symmetric = true;              // tangent is major-symmetric (no flow, no damage growth)
};

// Rates of the internal variables at a given effective stress (for the 0-D ODE driver).
struct LawRates {
  Strain viscoplastic_strain;
  Strain primary_strain;
  double damage = 0;
  double accumulated_viscoplastic_strain = 0;
};

class ViscoplasticDamageLaw {
 public:
  explicit ViscoplasticDamageLaw(const Material &material,
                                 TimeIntegration integration = TimeIntegration::BackwardEuler);

  // One implicit step from `old` (end of the last accepted step) to total strain `strain` over `dt`
  // (backward Euler or trapezoidal, as constructed; the trapezoidal step takes the start-of-step rates
  // from `old`).
  // dt = 0 gives the instantaneous (elastic, damaged) response. `guess` is where the scalar return map
  // starts (a viscoplastic increment; the last one the point took, scaled to dt, saves most iterations);
  // the answer does not depend on it. `drive_offset` is added to the equivalent stress in the damage
  // drive only: the nonlocal correction s_bar - s of the 3D cylinder (fem/LAW.md §2a), 0 for a local law.
  LawUpdate update(const LawState &old, const Strain &strain, double dt, double guess = 0,
                   double drive_offset = 0) const;

  // Rates at the effective stress `effective_stress` and state `state` (the continuous law).
  LawRates rates(const Stress &effective_stress, const LawState &state) const;

  // Drucker-Prager equivalent stress s = q - mu p (p mean stress, compression positive), Pa.
  double equivalent_stress(const Stress &stress) const;
  // Secondary creep rate phi(s) of the viscoplastic multiplier, 1/s; with its derivative d phi / d s
  // (one exp or pow for both).
  double creep_rate(double s) const;
  void creep_rate_and_derivative(double s, double &rate, double &derivative) const;
  // Damage driving function B(s) = damage_rate x^m or damage_rate (exp(m x) - 1), x = <s - threshold> /
  // reference_ucs, 1/s; and dB/ds.
  double damage_drive(double s) const;
  double damage_drive_derivative(double s) const;

  // Undamaged elastic stiffness and compliance.
  const Tangent &elastic_tangent() const { return stiffness_; }
  Strain elastic_strain(const Stress &stress) const;

  const Material &material() const { return m_; }
  TimeIntegration integration() const { return integration_; }
  double shear_modulus() const { return G_; }
  double bulk_modulus() const { return K_; }

 private:
  Material m_;
  TimeIntegration integration_;
  double G_, K_;
  Tangent stiffness_;
  double critical_residual_;  // (1 - critical_damage)^(damage_power + 1)
};

}  // namespace rockcreep::fem
