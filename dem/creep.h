// Creep (hold) stages: PSC corrosion interleaved with mechanical equilibration.
//
// One creep step of every scheme:
//   1. equilibrate at the current boundary conditions (servo platens keep the axial stress) until the
//      unbalanced-force ratio <= Solver::equilibrium_ratio, checked every `check_interval` steps after
//      `forced_steps`; not regained within Solver::creep_max_equilibrium_steps -> macroscopic failure;
//   2. no corroding bond (none with sigma_a <= sigma < sigma_c) -> long-term stable;
//   3. choose the creep step dt: `first_fraction` x t_min at the start and after any break (t_min: the
//      smallest estimated time to failure over the corroding bonds, psc_time_to_failure); after
//      `quiet_steps_to_grow` steps without a break dt grows by `growth`;
//   4. corrode every active bond over dt (psc_corrode), breaking those under 1% of their radius;
//   5. creep time += dt.
// Schemes are registered by name (Solver::creep_scheme):
//   "reference" — Itasca's PSC loop as DESIGN.md states it: t_min/4, doubling after 4 quiet steps,
//                 equilibrium checked every 500 steps after 10; failure after 50,000 steps out of it;
//   "fast"      — the same physics, stepped by accuracy instead of by t_min: each step is as long as
//                 lets no corroding bond lose more than max_radius_loss (20%) of its radius (so its
//                 stiffness, and the load it sheds to its neighbours, changes by a bounded amount between
//                 two equilibrations), and ends exactly when the next bond reaches its radius floor;
//                 equilibrium is checked every 25 steps, so no mechanical step is wasted past equilibrium;
//                 failure after 10,000 steps out of equilibrium (the longest equilibration that recovers
//                 is ~1,000 steps on the test specimens; run_hold reports it).
//   "fast-warm" — "fast" plus a warm start: each equilibration starts from the last creep step's
//                 displacement field scaled to the new step. Halves the steps per equilibration but moved
//                 t_f by -7% on the default specimen (the predicted jump breaks bonds of its own), so it is
//                 not the default.
// Default specimen, 80% UCS, seed 1: reference t_f 3.228e8 s, 963,520 mechanical steps in the hold;
// fast t_f 3.208e8 s (-0.6%), 154,545 steps (6.2x fewer), crack count +4%.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/engine.h"
#include "dem/psc.h"
#include "dem/records.h"

namespace rockcreep::dem {

struct CreepScheme {
  std::string name;
  double first_fraction = 0.25;
  int quiet_steps_to_grow = 4;
  double growth = 2.0;
  int check_interval = 500;
  int forced_steps = 10;
  double max_radius_loss = 0;  // > 0: accuracy-capped steps (see "fast") instead of t_min fractions
  bool warm_start = false;     // predict the next equilibrium from the last creep step's displacements
  int failure_steps = 0;       // > 0: equilibrium lost after this many steps (else the solver's limit)
};

// The scheme registered under `name`; throws std::out_of_range for an unknown name.
const CreepScheme &creep_scheme(const std::string &name);
std::vector<std::string> creep_scheme_names();

struct CorrosionSurvey {
  int active = 0;               // bonds with sigma_a <= sigma < sigma_c
  double t_min = 0;             // s, smallest estimated time to failure over them (inf if none)
  double max_stress_ratio = 0;  // largest sigma/sigma_c over all bonds
  double t_floor = 0;  // s, at fixed stress: the first time a corroding bond reaches its radius floor
  double t_cap = 0;    // s, the longest step in which no corroding bond loses more than `cap` of its radius
};
CorrosionSurvey survey_corrosion(const Engine &engine, const PscParams &p, double cap = 0.1);

// Corrodes every active bond of the engine over dt; breaks (and records) those under the radius floor.
// Returns the number broken.
int corrode_bonds(Engine &engine, const PscParams &p, double dt);

PscParams psc_params(const Material &m);

struct CreepControl {
  CreepScheme scheme;
  double equilibrium_ratio = 1e-4;
  std::int64_t max_equilibrium_steps = 50000;
  double duration = 0;  // s of creep time (infinite allowed with until_failure)
  bool until_failure = false;
  double fixed_step = 0;  // s; > 0 replaces the scheme's step choice by a fixed creep step
};

struct CreepHooks {
  std::function<void()> after_equilibrium;  // e.g. take a history sample
  std::function<bool()> stop_requested;     // polled once per creep step
  std::function<void(const std::string &)> log;
};

struct CreepOutcome {
  RunStatus status =
      RunStatus::Completed;     // Completed (duration reached), Failed, Stable, TimeLimit, Stopped
  double elapsed = 0;           // s of creep time in this hold
  double time_to_failure = -1;  // s, creep time at which equilibrium was lost (Failed only)
  std::int64_t creep_steps = 0;
  std::int64_t mechanical_steps = 0;
  std::int64_t longest_equilibration = 0;  // mechanical steps of the longest equilibration that succeeded
};

// Runs one hold stage on the engine as it stands (its walls and servos are the caller's), advancing
// engine.creep_time. The loop of this header's comment.
CreepOutcome run_hold(Engine &engine, const PscParams &p, const CreepControl &control,
                      const CreepHooks &hooks);

}  // namespace rockcreep::dem
