// What a stage means, decided in one place for both engines: the loads as functions of the time since the
// stage started, what a hold keeps, how confinement persists, when a strain-controlled ramp ends.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "protocol/stage.h"

namespace rockcreep::protocol {

// The specimen's state where a stage starts.
struct SpecimenState {
  double sigma1 = 0;        // Pa, axial stress (compression positive)
  double sigma3 = 0;        // Pa, confining pressure
  double axial_strain = 0;  // -, shortening positive
};

// One stage planned from the state it starts in.
//  - Confine ramps sigma3 to the stage's pressure and sigma1 by the same amount (hydrostatic), at
//    stress_rate.
//  - LoadStress and Unload ramp sigma1 linearly to the target at stress_rate.
//  - Hold keeps sigma1 at the target (the current sigma1 when the target is 0) for `duration`; a hold until
//    failure ends earlier when the specimen fails, and is stable when its creep has died out.
//  - LoadStrain closes the platens at axial_strain_rate until the stress falls below post_peak_fraction of
//    its peak after the peak, or the axial strain reaches axial_strain_limit.
//  - In every stage but Confine, sigma3 is the pressure the specimen starts it with.
struct StagePlan {
  StageKind kind = StageKind::Hold;
  double duration = 0;                      // s; infinity for a hold until failure without a limit
  bool strain_control = false;              // platen displacement prescribed (LoadStrain)
  bool ramp = false;                        // sigma1 or sigma3 changes during the stage
  bool until_failure = false;               // a hold that ends the run at failure
  double sigma1_start = 0, sigma1_end = 0;  // Pa
  double sigma3_start = 0, sigma3_end = 0;  // Pa
  double axial_strain_rate = 0;             // 1/s (LoadStrain)
  double axial_strain_limit = 0;            // -, LoadStrain ends here
  double post_peak_fraction = 0;            // LoadStrain

  double sigma1(double tau) const { return sigma1_start + (sigma1_end - sigma1_start) * fraction(tau); }
  double sigma3(double tau) const { return sigma3_start + (sigma3_end - sigma3_start) * fraction(tau); }
  // Rates of sigma1 and sigma3 while the ramp lasts (0 outside ramps).
  double sigma1_rate() const { return ramp && duration > 0 ? (sigma1_end - sigma1_start) / duration : 0; }
  double sigma3_rate() const { return ramp && duration > 0 ? (sigma3_end - sigma3_start) / duration : 0; }
  // The state the stage leaves when it runs its course (LoadStrain: sigma1 is then unknown, the start's).
  SpecimenState end_state() const;

 private:
  double fraction(double tau) const {
    if (!ramp || !(duration > 0)) return 1;
    return tau >= duration ? 1 : (tau <= 0 ? 0 : tau / duration);
  }
};

StagePlan plan_stage(const Stage &stage, const SpecimenState &state);

// A protocol that makes no sense, found before anything runs: `stage` indexes the protocol, `key` is the
// stage's key at fault (e.g. "axial_stress").
class ProtocolError : public std::runtime_error {
 public:
  ProtocolError(std::size_t stage, std::string key, const std::string &what)
      : std::runtime_error(what), stage_(stage), key_(std::move(key)) {}
  std::size_t stage() const { return stage_; }
  const std::string &key() const { return key_; }

 private:
  std::size_t stage_;
  std::string key_;
};

// Checks the values of stage `index` that every engine needs, by the stage's keys in a case file
// (pressure, rate, axial_stress, duration, axial_strain_rate, post_peak_fraction, max_axial_strain); throws
// ProtocolError "protocol[<index>].<key> = <value>: must be <range>". Engines add their own limits.
void check_stage(const Stage &stage, std::size_t index);

// Fills in what each stage inherits from the ones before it, as plan_stage will run it: every stage's
// confining_pressure becomes the pressure it runs at, a Confine's target_axial_stress its pressure, and a
// hold without a target the stress the stage before ended at. Throws ProtocolError for a hold with nothing
// to hold (after a strain-controlled ramp, whose end stress is not known in advance) and for an unload to a
// stress above the current one.
void resolve_protocol(std::vector<Stage> &stages);

}  // namespace rockcreep::protocol
