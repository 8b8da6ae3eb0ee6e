// One stage of a loading programme, the same for the DEM and the FEM (DESIGN.md "The comparator layers").
// Rock-mechanics signs: stresses are compression positive, in Pa; axial strain is shortening positive.
#pragma once

#include <limits>
#include <string>

namespace rockcreep::protocol {

enum class StageKind {
  Confine,  // ramp the confining pressure (and the axial stress with it: hydrostatic) to confining_pressure
  LoadStrain,  // platens close at axial_strain_rate until the post-peak drop or max_axial_strain
  LoadStress,  // ramp the axial stress to target_axial_stress at stress_rate
  Hold,        // keep the axial stress (target_axial_stress, or the current one when 0) for duration
  Unload       // ramp the axial stress down to target_axial_stress at stress_rate
};

// How a run ended; every engine reports one of these.
enum class RunStatus { Completed, Failed, Stable, TimeLimit, Stopped };

const char *to_string(StageKind k);  // "confine", "ramp (strain)", "ramp (stress)", "hold", "unload"
const char *to_string(RunStatus s);  // "completed", "failed", "stable", "time_limit", "stopped"

// The stage as a case file describes it. Confinement persists: confining_pressure is the target of a
// Confine stage; in every later stage the pressure is the one the last Confine left (plan_stage decides,
// resolve_protocol writes it into the stage for reports). Times are the time each engine integrates: the
// FEM's physical time; in the DEM a strain-controlled ramp runs in mechanical time (explicit dynamics must
// be quasi-static, not slow), stress ramps at the DEM's own quasi-static pace, and holds in creep time.
struct Stage {
  StageKind kind = StageKind::LoadStrain;
  std::string name;
  double confining_pressure = 0;   // Pa
  double axial_strain_rate = 0;    // 1/s (LoadStrain); no default: the engines' time scales differ
  double target_axial_stress = 0;  // Pa (LoadStress, Unload; Hold: 0 keeps the current stress)
  double stress_rate = 1e6;        // Pa/s (Confine, LoadStress, Unload)
  double duration = std::numeric_limits<double>::infinity();  // s (Hold); a time limit when until_failure
  bool until_failure = false;                                 // Hold: the run ends at failure
  double post_peak_fraction = 0.7;  // LoadStrain ends when the stress falls below this fraction of the peak
  double max_axial_strain = 0.02;  // LoadStrain ends at this axial strain anyway (absolute, not an increment)
};

}  // namespace rockcreep::protocol
