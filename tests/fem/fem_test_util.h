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

// Relative difference |a - b| / |b|.
inline double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

}  // namespace rockcreep::fem::testing
