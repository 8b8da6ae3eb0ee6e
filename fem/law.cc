// Viscoplastic-damage law: backward-Euler and trapezoidal return maps and their consistent tangent
// (fem/LAW.md §3–4).
#include "fem/law.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rockcreep::fem {

using dealii::outer_product;
using dealii::unit_symmetric_tensor;

namespace {
const Stress identity = unit_symmetric_tensor<3>();
// The deviatoric projector as stored by SymmetricTensor<4> (see the tangent in update()).
const struct DeviatorTable {
  double v[6][6];
  DeviatorTable() {
    const Tangent P = dealii::deviator_tensor<3>();
    for (unsigned a = 0; a < 6; ++a)
      for (unsigned b = 0; b < 6; ++b) v[a][b] = P.access_raw_entry(6 * a + b);
  }
  const double *operator[](unsigned a) const { return v[a]; }
} P_dev_raw;
// A deviatoric trial stress below this (Pa) has no direction; flow is then switched off.
constexpr double tiny_stress = 1e-6;
// exp() argument cap: creep rates beyond exp(700) are meaningless and would overflow.
constexpr double max_exponent = 700;

// T_ijkl = T_klij to round-off (e.g. associated von Mises flow without damage growth), so that the global
// tangent is symmetric and CG applies.
bool major_symmetric(const Tangent &t) {
  double scale = 0, asymmetry = 0;
  for (unsigned a = 0; a < 6; ++a)
    for (unsigned b = 0; b < 6; ++b) {
      const double tab = t.access_raw_entry(6 * a + b), tba = t.access_raw_entry(6 * b + a);
      scale = std::max(scale, std::abs(tab));
      asymmetry = std::max(asymmetry, std::abs(tab - tba));
    }
  return asymmetry <= 1e-12 * scale;
}
}  // namespace

ViscoplasticDamageLaw::ViscoplasticDamageLaw(const Material &material, TimeIntegration integration)
    : m_(material), integration_(integration) {
  G_ = m_.youngs_modulus / (2 * (1 + m_.poisson_ratio));
  K_ = m_.youngs_modulus / (3 * (1 - 2 * m_.poisson_ratio));
  stiffness_ = 2 * G_ * dealii::deviator_tensor<3>() + K_ * outer_product(identity, identity);
  critical_residual_ = std::pow(1 - m_.critical_damage, m_.damage_power + 1);
}

Strain ViscoplasticDamageLaw::elastic_strain(const Stress &stress) const {
  return dealii::deviator(stress) / (2 * G_) + dealii::trace(stress) / (9 * K_) * identity;
}

double ViscoplasticDamageLaw::equivalent_stress(const Stress &stress) const {
  const Stress s = dealii::deviator(stress);
  const double q = std::sqrt(1.5 * (s * s));
  const double p = -dealii::trace(stress) / 3;  // compression positive
  return q - m_.pressure_sensitivity * p;
}

// phi(s) = A (exp(b x) - 1) or A x^n with x = <s - s_th> / sigma_ref (LAW.md eq. 5).
double ViscoplasticDamageLaw::creep_rate(double s) const {
  if (s <= m_.creep_threshold || m_.creep_rate == 0) return 0;
  const double x = (s - m_.creep_threshold) / m_.reference_ucs;
  if (m_.stress_law == CreepStressLaw::Exponential)
    return m_.creep_rate * std::expm1(std::min(m_.stress_sensitivity * x, max_exponent));
  return m_.creep_rate * std::pow(x, m_.creep_exponent);
}

void ViscoplasticDamageLaw::creep_rate_and_derivative(double s, double &rate, double &derivative) const {
  rate = derivative = 0;
  if (s <= m_.creep_threshold || m_.creep_rate == 0) return;
  const double x = (s - m_.creep_threshold) / m_.reference_ucs;
  if (m_.stress_law == CreepStressLaw::Exponential) {
    const double bx = std::min(m_.stress_sensitivity * x, max_exponent);
    const double e = std::exp(bx);
    rate = m_.creep_rate * (bx < 1e-3 ? std::expm1(bx) : e - 1);  // e - 1 loses digits for small bx
    derivative = m_.creep_rate * m_.stress_sensitivity / m_.reference_ucs * e;
    return;
  }
  const double xn1 = std::pow(x, m_.creep_exponent - 1);
  rate = m_.creep_rate * xn1 * x;
  derivative = m_.creep_rate * m_.creep_exponent / m_.reference_ucs * xn1;
}

// B(s) = A_D <(s - s_th)/sigma_ref>^m or A_D (exp(m x) - 1) (LAW.md eq. 7).
double ViscoplasticDamageLaw::damage_drive(double s) const {
  if (!m_.damage_enabled || s <= m_.creep_threshold) return 0;
  const double x = (s - m_.creep_threshold) / m_.reference_ucs;
  if (m_.damage_law == DamageStressLaw::Exponential)
    return m_.damage_rate * std::expm1(std::min(m_.damage_exponent * x, max_exponent));
  return m_.damage_rate * std::pow(x, m_.damage_exponent);
}

double ViscoplasticDamageLaw::damage_drive_derivative(double s) const {
  if (!m_.damage_enabled || s <= m_.creep_threshold) return 0;
  const double x = (s - m_.creep_threshold) / m_.reference_ucs;
  if (m_.damage_law == DamageStressLaw::Exponential) {
    const double mx = m_.damage_exponent * x;
    return mx >= max_exponent ? 0 : m_.damage_rate * m_.damage_exponent / m_.reference_ucs * std::exp(mx);
  }
  return m_.damage_rate * m_.damage_exponent / m_.reference_ucs * std::pow(x, m_.damage_exponent - 1);
}

LawRates ViscoplasticDamageLaw::rates(const Stress &effective_stress, const LawState &state) const {
  LawRates r;
  const Stress dev = dealii::deviator(effective_stress);
  const double q = std::sqrt(1.5 * (dev * dev));
  const double s = equivalent_stress(effective_stress);
  if (std::isfinite(m_.primary_viscosity))
    r.primary_strain = (1.5 * dev - m_.primary_modulus * state.primary_strain) / m_.primary_viscosity;
  const double gamma_dot = q > tiny_stress ? creep_rate(s) : 0;
  r.accumulated_viscoplastic_strain = gamma_dot;
  if (gamma_dot > 0) r.viscoplastic_strain = gamma_dot * (1.5 * dev / q + m_.dilatancy / 3 * identity);
  if (m_.damage_enabled) r.damage = damage_drive(s) / std::pow(1 - state.damage, m_.damage_power);
  return r;
}

// ---------------------------------------------------------------------------------------------------
// Backward-Euler step (LAW.md §3). With the Kelvin update eps_k = a eps_k^n + c s~ and the flow
// direction (3/2) s~/q~ + (beta/3) I, the effective deviator stays parallel to its trial value
// s~* = 2G (dev(eps - eps_vp^n) - a eps_k^n), so the whole step reduces to one scalar equation
//     f(dg) = dg - dt phi(s(dg)) = 0,   s(dg) = (q* - 3G dg)/(1 + 2Gc) - mu (p* + K beta dg),
// monotone in dg, solved by Newton from dg = 0 inside the bracket [0, dg(s = threshold)].
// Damage then follows from the converged s with the stress frozen over the step, integrated exactly:
//     (1 - D)^(k+1) = (1 - D^n)^(k+1) - (k+1) dt B(s).
//
// Trapezoidal step (LAW.md §3a): every rate is the mean of its value at the start (stored in `old`) and
// at the end of the step. The start-of-step halves are constants of the step, so they shift the state the
// step starts from, eps_vp^n + dt/2 (d eps_vp/dt)^n and eps_k^n + dt/2 (d eps_k/dt)^n, and the end-of-step
// halves are a backward-Euler step of dt/2 from there: the same scalar equation with dt/2, the same
// tangent. Damage takes the trapezoidal integral of the drive, exactly in D:
//     (1 - D)^(k+1) = (1 - D^n)^(k+1) - (k+1) dt/2 (B^n + B(s)).
// ---------------------------------------------------------------------------------------------------
LawUpdate ViscoplasticDamageLaw::update(const LawState &old, const Strain &strain, double dt, double guess,
                                        double drive_offset) const {
  LawUpdate out;
  const double G = G_, K = K_, mu = m_.pressure_sensitivity, beta = m_.dilatancy;
  // A point at critical damage (a crack) flows as fast as its stress allows and does not limit the step:
  // its relaxation is stiff, which the trapezoidal rule (not L-stable) would let overshoot; it takes
  // backward-Euler steps.
  const bool trapezoidal =
      integration_ == TimeIntegration::Trapezoidal && dt > 0 && old.damage < m_.critical_damage;
  // The implicit part of the step: all of it (backward Euler) or its end-of-step half (trapezoidal),
  // from the state shifted by the start-of-step half of the rates.
  const double dt_end = trapezoidal ? dt / 2 : dt;
  const Strain vp_start = trapezoidal ? Strain(old.viscoplastic_strain + dt_end * old.viscoplastic_rate)
                                      : old.viscoplastic_strain;
  const Strain k_start =
      trapezoidal ? Strain(old.primary_strain + dt_end * old.primary_rate) : old.primary_strain;
  const double gamma_start =
      old.accumulated_viscoplastic_strain + (trapezoidal ? dt_end * old.multiplier_rate : 0);
  if (trapezoidal) guess *= 0.5;  // the caller's guess is of the whole step's multiplier

  // Kelvin (primary) element, backward Euler over dt_end: eps_k = a eps_k^start + c s~.
  double a = 1, c = 0;
  if (dt > 0 && std::isfinite(m_.primary_viscosity)) {
    a = 1 / (1 + dt_end * m_.primary_modulus / m_.primary_viscosity);
    c = 1.5 * dt_end / m_.primary_viscosity * a;
  }
  const double h = 1 + 2 * G * c;

  const Strain e_trial = dealii::deviator(strain - vp_start) - a * k_start;
  const Stress s_trial = 2 * G * e_trial;
  const double q_trial = std::sqrt(1.5 * (s_trial * s_trial));
  const double p_trial = -K * dealii::trace(strain - vp_start);
  const bool has_direction = q_trial > tiny_stress;
  const Stress n_hat = has_direction ? Stress(s_trial / q_trial) : Stress();

  const double s_gamma = -3 * G / h - mu * K * beta;  // ds/d(dg) < 0 for admissible parameters
  auto s_of = [&](double dg) { return (q_trial - 3 * G * dg) / h - mu * (p_trial + K * beta * dg); };

  // Scalar return map for the viscoplastic multiplier.
  double dg = 0;
  const double s0 = s_of(0);
  if (dt > 0 && has_direction && creep_rate(s0) > 0) {
    double lo = 0, hi = q_trial / (3 * G);
    if (s_gamma < 0) hi = std::min(hi, (s0 - m_.creep_threshold) / (-s_gamma));
    if (guess > 0 && guess < hi) dg = guess;
    out.converged = false;
    for (int it = 0; it < 200; ++it) {
      const double s = s_of(dg);
      double phi, dphi;
      creep_rate_and_derivative(s, phi, dphi);
      const double f = dg - dt_end * phi;
      const double fp = 1 - dt_end * dphi * s_gamma;
      if (f < 0)
        lo = dg;
      else
        hi = dg;
      double next = dg - f / fp;
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const double change = std::abs(next - dg);
      dg = next;
      if (change <= 1e-13 * dg || hi - lo <= 1e-15 * hi) {
        out.converged = true;
        break;
      }
    }
  }

  const double q_eff = (q_trial - 3 * G * dg) / h;
  const double p_eff = p_trial + K * beta * dg;
  const double s = q_eff - mu * p_eff;
  const Stress sigma_eff = q_eff * n_hat - p_eff * identity;

  const Strain direction = 1.5 * n_hat + beta / 3 * identity;
  out.state.viscoplastic_strain = vp_start + dg * direction;
  out.state.primary_strain = a * k_start + c * q_eff * n_hat;
  out.state.accumulated_viscoplastic_strain = gamma_start + dg;
  out.viscoplastic_increment =
      out.state.accumulated_viscoplastic_strain - old.accumulated_viscoplastic_strain;
  {
    const Strain d = out.state.primary_strain - old.primary_strain;
    out.primary_increment = std::sqrt(2.0 / 3.0 * (d * d));
  }
  out.equivalent_stress = s;

  // Damage with the stress frozen over the step; its drive is s plus the nonlocal offset (a constant
  // over the step, so dD/ds is unchanged).
  // Trapezoidal: the drive integral dt/2 (B^n + B).
  double D = old.damage, dD_ds = 0;
  const double s_drive = s + drive_offset;
  const double B = damage_drive(s_drive);
  const double drive_integral = dt > 0 ? dt_end * (B + (trapezoidal ? old.damage_drive : 0)) : 0;
  if (drive_integral > 0) {
    const double k1 = m_.damage_power + 1;
    const double R = std::pow(1 - old.damage, k1) - k1 * drive_integral;
    if (R <= critical_residual_) {
      D = std::max(old.damage, m_.critical_damage);
      out.failed = true;
    } else {
      const double root = std::pow(R, 1 / k1);  // 1 - D
      D = 1 - root;
      dD_ds = root / R * dt_end * damage_drive_derivative(s_drive);
    }
  }
  if (old.damage >= m_.critical_damage) out.failed = true;
  out.state.damage = D;
  out.damage_increment = D - old.damage;
  out.stress = (1 - D) * sigma_eff;

  // The rates at the end of the step (the next trapezoidal step's start-of-step rates).
  const double phi_end = has_direction ? creep_rate(s) : 0;
  out.state.multiplier_rate = phi_end;
  out.state.viscoplastic_rate = phi_end > 0 ? Strain(phi_end * direction) : Strain();
  if (std::isfinite(m_.primary_viscosity))
    out.state.primary_rate =
        (1.5 * q_eff * n_hat - m_.primary_modulus * out.state.primary_strain) / m_.primary_viscosity;
  out.state.damage_drive = D >= m_.critical_damage ? 0 : B;

  // Consistent tangent (LAW.md §4): implicit differentiation of the scalar equation, then the chain rule,
  //   T = (1 - D) [n (x) dq + k (P_dev - 3/2 n (x) n) - I (x) dp] - sigma_eff (x) dD/ds ds,
  // k = 2G q_eff / q_trial (2G/h, n = 0 without a flow direction). Computed entry by entry on the
  // storage of SymmetricTensor<4> (a 6x6 table over the independent index pairs ij, kl, on which outer
  // products and sums act entrywise): the tensor-algebra form costs several times more.
  Strain dq, dp, ds;  // derivatives of q_eff, p_eff and s with respect to the strain
  double k;
  if (has_direction) {
    const Strain ds_partial = 3 * G / h * n_hat + mu * K * identity;
    Strain d_dg;
    if (dg > 0) {
      double phi, dphi;
      creep_rate_and_derivative(s, phi, dphi);
      const double g = dt_end * dphi;
      d_dg = g / (1 - g * s_gamma) * ds_partial;
    }
    dq = (3 * G * n_hat - 3 * G * d_dg) / h;
    dp = -K * identity + K * beta * d_dg;
    ds = ds_partial + s_gamma * d_dg;
    k = q_eff * (2 * G / q_trial);
  } else {
    dp = -K * identity;
    ds = mu * K * identity;
    k = 2 * G / h;
  }
  double n[6], dqr[6], dpr[6], dsr[6], sr[6];
  for (unsigned a = 0; a < 6; ++a) {
    n[a] = n_hat.access_raw_entry(a);
    dqr[a] = dq.access_raw_entry(a);
    dpr[a] = dp.access_raw_entry(a);
    dsr[a] = dD_ds * ds.access_raw_entry(a);
    sr[a] = sigma_eff.access_raw_entry(a);
  }
  for (unsigned a = 0; a < 6; ++a) {
    const double id = a < 3 ? 1 : 0;
    for (unsigned b = 0; b < 6; ++b)
      out.tangent.access_raw_entry(6 * a + b) =
          (1 - D) * (n[a] * dqr[b] + k * (P_dev_raw[a][b] - 1.5 * n[a] * n[b]) - id * dpr[b]) -
          sr[a] * dsr[b];
  }
  out.symmetric = (dg == 0 && dD_ds == 0) || major_symmetric(out.tangent);
  return out;
}

}  // namespace rockcreep::fem
