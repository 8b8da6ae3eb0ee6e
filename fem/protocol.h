// The loading protocol as boundary loads in time, shared by the 3D cylinder and the 0-D driver.
// Rock-mechanics signs: sigma1 (axial) and sigma3 (confining) are compression positive, in Pa.
#pragma once

#include <limits>

#include "fem/config.h"

namespace rockcreep::fem {

// What one stage does to the specimen, as functions of the time tau since the stage started.
// Confine ramps sigma3 to the stage's confining pressure and sigma1 by the same amount (hydrostatic).
// LoadStress and Unload ramp sigma1 linearly at stress_rate. Hold puts sigma1 at target_axial_stress
// (or keeps the current sigma1 when the target is 0) for `duration` (a hold until failure ends earlier
// when the specimen fails; its duration, infinite by default, is its time limit). LoadStrain moves the platen
// at axial_strain_rate. In every stage but Confine, sigma3 is the stage's confining_pressure from its start.
struct StagePlan {
  StageKind kind = StageKind::Hold;
  double duration = 0;                      // s; infinity for a hold until failure or stability
  bool strain_control = false;              // platen displacement prescribed (LoadStrain)
  bool ramp = false;                        // sigma1 or sigma3 changes during the stage
  double sigma1_start = 0, sigma1_end = 0;  // Pa
  double sigma3_start = 0, sigma3_end = 0;  // Pa
  double axial_strain_rate = 0;             // 1/s, shortening positive (LoadStrain)

  double sigma1(double tau) const { return sigma1_start + (sigma1_end - sigma1_start) * fraction(tau); }
  double sigma3(double tau) const { return sigma3_start + (sigma3_end - sigma3_start) * fraction(tau); }
  // Rates of sigma1 and sigma3 while the ramp lasts (0 outside ramps).
  double sigma1_rate() const { return ramp && duration > 0 ? (sigma1_end - sigma1_start) / duration : 0; }
  double sigma3_rate() const { return ramp && duration > 0 ? (sigma3_end - sigma3_start) / duration : 0; }

 private:
  double fraction(double tau) const {
    if (!ramp || !(duration > 0)) return 1;
    return tau >= duration ? 1 : (tau <= 0 ? 0 : tau / duration);
  }
};

// Plans a stage from the current state; axial_strain is the current axial strain (for LoadStrain's limit).
inline StagePlan plan_stage(const Stage &stage, double sigma1, double sigma3, double axial_strain) {
  StagePlan p;
  p.kind = stage.kind;
  p.sigma1_start = p.sigma1_end = sigma1;
  p.sigma3_start = sigma3;
  p.sigma3_end = stage.confining_pressure;
  switch (stage.kind) {
    case StageKind::Confine: {
      const double change = stage.confining_pressure - sigma3;
      p.sigma1_end = sigma1 + change;
      p.duration = std::abs(change) / stage.stress_rate;
      p.ramp = true;
      break;
    }
    case StageKind::LoadStress:
    case StageKind::Unload:
      p.sigma3_start = stage.confining_pressure;
      p.sigma1_end = stage.target_axial_stress;
      p.duration = std::abs(stage.target_axial_stress - sigma1) / stage.stress_rate;
      p.ramp = true;
      break;
    case StageKind::Hold:
      p.sigma3_start = stage.confining_pressure;
      if (stage.target_axial_stress > 0) p.sigma1_start = p.sigma1_end = stage.target_axial_stress;
      p.duration = stage.duration;  // infinite for a hold until failure without a time limit
      break;
    case StageKind::LoadStrain:
      p.sigma3_start = stage.confining_pressure;
      p.strain_control = true;
      p.axial_strain_rate = stage.axial_strain_rate;
      p.duration = std::max(0.0, stage.max_axial_strain - axial_strain) / stage.axial_strain_rate;
      break;
  }
  return p;
}

}  // namespace rockcreep::fem
