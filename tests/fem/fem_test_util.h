// Shared helpers of the FEM tests: an observer that records the history, and small configurations.
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include "fem/config.h"
#include "fem/records.h"

namespace rockcreep::fem::testing {

struct Recorder : Observer {
  std::vector<HistorySample> samples;
  void on_sample(const HistorySample &s) override { samples.push_back(s); }
};

// Linear elastic sandstone: no creep, no damage, no primary creep.
inline Material elastic_material() {
  Material m;
  m.creep_rate = 0;
  m.damage_enabled = false;
  m.primary_viscosity = std::numeric_limits<double>::infinity();
  return m;
}

// A fast creep law for tests: Norton-type power law and strong Kachanov damage, so that a hold at 0.8 of
// the reference UCS fails within hours and a constant-strain-rate test at 1e-5/s softens after a peak.
inline Material fast_creep_material() {
  Material m;
  m.stress_law = CreepStressLaw::Power;
  m.creep_rate = 5e-6;
  m.damage_rate = 0.1;
  return m;
}

// The FEM law of validation/cases/fem_*.yaml, fitted by hand to the seed's creep rates (its UCS, with
// frictionless ends, is 44.31 MPa; t_f at 80% of it 47,196 s).
inline Material seed_fit_material() {
  Material m;
  m.youngs_modulus = 12.4e9;
  m.poisson_ratio = 0.29;
  m.reference_ucs = 47.27e6;
  m.stress_law = CreepStressLaw::Exponential;
  m.creep_rate = 1.355e-8;
  m.stress_sensitivity = 15;
  m.creep_threshold = 22e6;
  m.pressure_sensitivity = 0.6;
  m.dilatancy = 1.875;
  m.primary_modulus = 60e9;
  m.primary_viscosity = 1e15;
  m.damage_rate = 0.0035;
  m.damage_exponent = 4;
  m.damage_power = 2;
  m.critical_damage = 0.9;
  return m;
}

// A coarse cylinder (40 cells, one refinement: the frictionless-end pins need it): enough for homogeneous
// (frictionless-end) states, which Q1 represents exactly.
inline Mesh coarse_mesh() {
  Mesh m;
  m.refinements = 1;
  m.axial_subdivisions = 1;
  return m;
}

inline Stage load_strain(double rate, double confining = 0) {
  Stage s;
  s.kind = StageKind::LoadStrain;
  s.name = "compress";
  s.axial_strain_rate = rate;
  s.confining_pressure = confining;
  return s;
}

inline Stage confine(double pressure, double rate = 1e6) {
  Stage s;
  s.kind = StageKind::Confine;
  s.name = "confine";
  s.confining_pressure = pressure;
  s.stress_rate = rate;
  return s;
}

inline Stage load_stress(double target, double confining = 0, double rate = 1e6) {
  Stage s;
  s.kind = StageKind::LoadStress;
  s.name = "load";
  s.target_axial_stress = target;
  s.confining_pressure = confining;
  s.stress_rate = rate;
  return s;
}

inline Stage hold(double duration, double confining = 0, bool until_failure = false) {
  Stage s;
  s.kind = StageKind::Hold;
  s.name = "hold";
  s.duration = duration;
  s.until_failure = until_failure;
  s.confining_pressure = confining;
  return s;
}

inline Stage unload(double target, double confining = 0, double rate = 1e6) {
  Stage s = load_stress(target, confining, rate);
  s.kind = StageKind::Unload;
  s.name = "unload";
  return s;
}

// Relative difference |a - b| / |b|.
inline double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace rockcreep::fem::testing
