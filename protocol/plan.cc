#include "protocol/plan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace rockcreep::protocol {

const char *to_string(StageKind k) {
  switch (k) {
    case StageKind::Confine:
      return "confine";
    case StageKind::LoadStrain:
      return "ramp (strain)";
    case StageKind::LoadStress:
      return "ramp (stress)";
    case StageKind::Hold:
      return "hold";
    case StageKind::Unload:
      return "unload";
  }
  return "?";
}

const char *to_string(RunStatus s) {
  switch (s) {
    case RunStatus::Completed:
      return "completed";
    case RunStatus::Failed:
      return "failed";
    case RunStatus::Stable:
      return "stable";
    case RunStatus::TimeLimit:
      return "time_limit";
    case RunStatus::Stopped:
      return "stopped";
  }
  return "unknown";
}

SpecimenState StagePlan::end_state() const {
  SpecimenState s;
  s.sigma1 = sigma1_end;
  s.sigma3 = sigma3_end;
  s.axial_strain = axial_strain_limit;
  return s;
}

StagePlan plan_stage(const Stage &stage, const SpecimenState &state) {
  StagePlan p;
  p.kind = stage.kind;
  p.sigma1_start = p.sigma1_end = state.sigma1;
  p.sigma3_start = p.sigma3_end = state.sigma3;
  p.axial_strain_limit = state.axial_strain;
  switch (stage.kind) {
    case StageKind::Confine: {
      const double change = stage.confining_pressure - state.sigma3;
      p.sigma3_end = stage.confining_pressure;
      p.sigma1_end = state.sigma1 + change;
      p.duration = std::abs(change) / stage.stress_rate;
      p.ramp = true;
      break;
    }
    case StageKind::LoadStress:
    case StageKind::Unload:
      p.sigma1_end = stage.target_axial_stress;
      p.duration = std::abs(stage.target_axial_stress - state.sigma1) / stage.stress_rate;
      p.ramp = true;
      break;
    case StageKind::Hold:
      if (stage.target_axial_stress > 0) p.sigma1_start = p.sigma1_end = stage.target_axial_stress;
      p.duration = stage.duration;
      p.until_failure = stage.until_failure;
      break;
    case StageKind::LoadStrain:
      p.strain_control = true;
      p.axial_strain_rate = stage.axial_strain_rate;
      p.axial_strain_limit = stage.max_axial_strain;
      p.post_peak_fraction = stage.post_peak_fraction;
      p.duration = std::max(0.0, stage.max_axial_strain - state.axial_strain) / stage.axial_strain_rate;
      break;
  }
  return p;
}

namespace {
void require(bool ok, std::size_t index, const char *key, double value, const char *allowed) {
  if (ok) return;
  char v[64];
  std::snprintf(v, sizeof v, "%.6g", value);
  throw ProtocolError(index, key,
                      "protocol[" + std::to_string(index) + "]." + key + " = " + v + ": must be " + allowed);
}
}  // namespace

void check_stage(const Stage &st, std::size_t k) {
  require(st.confining_pressure >= 0 && std::isfinite(st.confining_pressure), k, "pressure",
          st.confining_pressure, ">= 0 Pa");
  switch (st.kind) {
    case StageKind::Confine:
      require(st.stress_rate > 0 && std::isfinite(st.stress_rate), k, "rate", st.stress_rate, "> 0 Pa/s");
      break;
    case StageKind::LoadStress:
    case StageKind::Unload:
      require(st.target_axial_stress >= 0 && std::isfinite(st.target_axial_stress), k, "axial_stress",
              st.target_axial_stress, ">= 0 Pa");
      require(st.stress_rate > 0 && std::isfinite(st.stress_rate), k, "rate", st.stress_rate, "> 0 Pa/s");
      break;
    case StageKind::Hold:
      require(st.target_axial_stress >= 0 && std::isfinite(st.target_axial_stress), k, "axial_stress",
              st.target_axial_stress, ">= 0 Pa (0: hold the current stress)");
      require(st.duration > 0, k, "duration", st.duration, "> 0 s");
      require(std::isfinite(st.duration) || st.until_failure, k, "duration", st.duration,
              "finite unless the hold is until failure");
      break;
    case StageKind::LoadStrain:
      require(st.axial_strain_rate > 0 && std::isfinite(st.axial_strain_rate), k, "axial_strain_rate",
              st.axial_strain_rate, "> 0 1/s");
      require(st.post_peak_fraction > 0 && st.post_peak_fraction < 1, k, "post_peak_fraction",
              st.post_peak_fraction, "in (0, 1)");
      require(st.max_axial_strain > 0 && st.max_axial_strain < 0.5, k, "max_axial_strain",
              st.max_axial_strain, "in (0, 0.5)");
      break;
  }
}

void resolve_protocol(std::vector<Stage> &stages) {
  double sigma3 = 0;
  double sigma1 = 0;         // the axial stress the previous stage ended at ...
  bool sigma1_known = true;  // ... unknown after a strain-controlled ramp
  for (std::size_t k = 0; k < stages.size(); ++k) {
    Stage &s = stages[k];
    switch (s.kind) {
      case StageKind::Confine:
        sigma1 += s.confining_pressure - sigma3;  // hydrostatic
        sigma3 = s.confining_pressure;
        s.target_axial_stress = sigma1_known ? sigma1 : sigma3;
        break;
      case StageKind::LoadStrain:
        sigma1_known = false;
        break;
      case StageKind::LoadStress:
        sigma1 = s.target_axial_stress;
        sigma1_known = true;
        break;
      case StageKind::Hold:
        if (!(s.target_axial_stress > 0)) {
          if (!sigma1_known)
            throw ProtocolError(k, "axial_stress",
                                "is required here: the stage before is a strain-controlled ramp, so there is "
                                "no stress to hold");
          s.target_axial_stress = sigma1;
        }
        sigma1 = s.target_axial_stress;
        sigma1_known = true;
        break;
      case StageKind::Unload:
        if (sigma1_known && s.target_axial_stress > sigma1 * (1 + 1e-12)) {
          char now[64];
          std::snprintf(now, sizeof now, "%.6g MPa", sigma1 / 1e6);
          throw ProtocolError(k, "axial_stress",
                              std::string("is above the current axial stress ") + now + "; use ramp to load");
        }
        sigma1 = s.target_axial_stress;
        sigma1_known = true;
        break;
    }
    s.confining_pressure = sigma3;
  }
}

}  // namespace rockcreep::protocol
