// Creep (hold) stages: PSC corrosion interleaved with mechanical equilibration.
//
// One creep step of every scheme:
//   1. equilibrate at the current boundary conditions (servo platens keep the axial stress) until the
//      unbalanced-force ratio <= the equilibrium ratio, checked every `check_interval` steps after
//      `forced_steps`; not regained within `failure_steps` (or Solver::creep_max_equilibrium_steps)
//      -> macroscopic failure, and the hold's time to failure is the creep time it was lost at (the end of
//      the creep step before; "rapid": its middle, CreepScheme::failure_at_step_middle);
//   2. no corroding bond (none with sigma_a <= sigma < sigma_c) -> long-term stable;
//   3. choose the creep step dt (by the scheme, below);
//   4. corrode every active bond over dt at its present stress (psc_corrode; "rapid": along its stress
//      path), breaking those that fall under 1% of their radius;
//   5. creep time += dt.
// Schemes are registered by name (Solver::creep_scheme):
//   "reference" - Itasca's PSC loop as DESIGN.md states it: dt = t_min/4 at the start and after any
//                 break (t_min: the smallest estimated time to failure over the corroding bonds,
//                 psc_time_to_failure), doubling after 4 steps without a break; equilibrium ratio
//                 Solver::equilibrium_ratio (1e-4) checked every 500 steps after 10; failure after
//                 50,000 steps out of equilibrium.
//   "fast"      - the same physics, stepped by accuracy instead of by t_min: each step is as long as
//                 lets no corroding bond lose more than 20% of its original section area (R^2 - R'^2 <=
//                 0.2 R0^2), so the load a bond sheds to its neighbours between two equilibrations is
//                 bounded and a bond needs ~5 steps from intact to its floor, however fast it corrodes;
//                 bonds that pass their floor in a step break at its end. Equilibrium ratio 3e-4 (a
//                 bond's stress is then known to a few 1e-4 of the largest contact force, which moves its
//                 corrosion rate by < 1%), checked every 5 steps after 10, so little is cycled past
//                 equilibrium; failure after 10,000 steps out of equilibrium (the longest equilibration
//                 that recovers is < 2,000 steps on the default specimen; the collapse has formed > 95%
//                 of its cracks by 8,000 steps).
//                 Tried and dropped: caps relative to the current radius (a bond then needs ~20 steps to
//                 its floor: 6x fewer steps than the reference, not 10x); landing exactly on floor events
//                 (+40% steps, no gain in accuracy); a cap of 10% of the area (t_f +21% at 90% UCS:
//                 smaller load sheds trigger the final cascade later than the reference's steps do);
//                 ratio 1e-3 (t_f +9% at 90% UCS); ramping the corrosion in over 10 steps (no gain);
//                 warm-starting each equilibration from the last step's displacements (t_f -7%).
//   "rapid"     - fast's step rule with these changes:
//                 * each bond corrodes along its stress path instead of at fixed stress
//                   (psc_corrode_along_path): as its section shrinks its stress grows, by the exponent its
//                   previous creep step showed, and the exponential rate is integrated along that growth;
//                   holding the stress fixed lags it (first order in the step) and biases t_f long;
//                 * area cap 50% of the original section (a bond from intact to its floor in ~2 steps);
//                 * equilibrations on equalised masses (Engine::equalise_masses: every ball relaxes at the
//                   stiffest one's rate), at 0.4 of the masses that put each ball at the time step's own
//                   safety margin (a disturbance then crosses a ball in fewer steps; 0.4 keeps Gershgorin's
//                   bound on the translational rows at the default safety), to a ratio of 2e-3, checked
//                   every 5 steps after 10; equilibrium is lost after 5,000 steps, or as soon as one
//                   equilibration has broken more than 4% of the bonds intact at its start (a runaway
//                   cascade; README "Creep (PSC)" gives the largest cascades that recovered);
//                 * the collapse then goes on in chunks of 500 steps while a chunk adds at least 5% of
//                   the cracks formed since the failing equilibration began, up to 2,500 steps after
//                   equilibrium was lost: the failure pattern forms, and the cycling after it is saved;
//                 * the servo platens may move 1.5x Solver::servo_max_velocity, and 3x from the loss of
//                   equilibrium on: only the collapse drives them at the cap, and the reference crushes
//                   its collapsing specimen for 50,000 steps, rapid for a few thousand;
//                 * the time to failure is the middle of the creep step after which equilibrium was lost
//                   (CreepScheme::failure_at_step_middle): near failure rapid's steps can be a sizeable
//                   part of the hold (README "Creep (PSC)"), where the reference's are very short.
// Measured on the default specimen to failure against the reference: README "Creep (PSC)" and
// benchmarks/creep_schemes.cc (bench_creep_schemes: several packing seeds, the reference's results kept
// in a cache file); BM_DemCreep (benchmarks/dem_benchmark.cc) times the schemes on one specimen.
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
  // Step choice, reference form: first_fraction x t_min at the start and after a break, x growth after
  // quiet_steps_to_grow steps without one.
  double first_fraction = 0.25;
  int quiet_steps_to_grow = 4;
  double growth = 2.0;
  // > 0: accuracy-capped steps instead: no corroding bond loses more than this fraction of its original
  // section area in one step.
  double max_area_loss = 0;
  // Equilibration.
  double equilibrium_ratio = 0;  // > 0: replaces Solver::equilibrium_ratio in holds
  int check_interval = 500;
  int forced_steps = 10;
  int failure_steps = 0;  // > 0: equilibrium lost after this many steps (else the solver's limit)
  // Each bond corrodes along its stress path (psc_corrode_along_path) instead of at fixed stress.
  bool stress_path = false;
  // Quasi-static relaxation: every equilibration on equalised masses (Engine::equalise_masses), at
  // `mass_fraction` of the masses that put every ball at the time step's own safety margin.
  bool equalise_masses = false;
  // > 0: an equilibration that breaks more than this fraction of the bonds intact at its start has lost
  // equilibrium there (a runaway cascade), without cycling on to the failure_steps budget.
  double runaway_fraction = 0;
  // > 0: once equilibrium is lost, the collapse goes on in chunks of `collapse_chunk` steps while a chunk
  // adds at least this fraction of the cracks formed since the failing equilibration began, up to
  // `collapse_steps` steps after equilibrium was lost (the failure pattern forms; the cycling after it has
  // nothing to add). 0: the collapse is the failing equilibration.
  double collapse_quiet_fraction = 0;
  int collapse_chunk = 1000;
  int collapse_steps = 10000;
  // The hold's servo walls may move this many times Solver::servo_max_velocity (Engine::set_servo_speedup).
  // The cap binds only where a wall's force is far from its target: in the collapse, which then crushes the
  // specimen as far in fewer steps; equilibrations that recover seldom reach it, so t_f does not move
  // (README, "Creep (PSC)").
  double servo_speedup = 1.0;
  // > 0: the servo speedup from the loss of equilibrium to the hold's end, in place of servo_speedup.
  double collapse_servo_speedup = 0;
  // Where in the creep step after which equilibrium is lost the time to failure is put: false, at its end
  // (the creep time the failing equilibration ran at); true, at its middle. Equilibrium held at the step's
  // start and is lost by its end, so the loss lies within it: its end is late by up to the whole step,
  // its middle by at most half of it either way. With the middle, the failing equilibration, its cracks
  // and the collapse after it run at that creep time.
  bool failure_at_step_middle = false;
  double mass_fraction = 1.0;  // in (0, 1]; see equalise_masses
};

// The scheme registered under `name`; throws std::out_of_range for an unknown name.
const CreepScheme &creep_scheme(const std::string &name);
std::vector<std::string> creep_scheme_names();

struct CorrosionSurvey {
  int active = 0;    // bonds with sigma_a <= sigma < sigma_c
  double t_min = 0;  // s, smallest estimated time to failure over them (inf if none, or not asked for)
  double t_cap = 0;  // s, the longest step in which no corroding bond loses more than `area_cap` of its
                     // original section area (R^2 - R'^2 <= area_cap R0^2) at fixed stress
};
// t_min (a bisection per bond) only when `with_t_min`: the reference step rule needs it, the capped one
// does not.
// With `stress_path`, t_cap along each bond's stress path (psc_time_along_path).
CorrosionSurvey survey_corrosion(const Engine &engine, const PscParams &p, double area_cap, bool with_t_min,
                                 bool stress_path = false);

// Corrodes every active bond of the engine over dt; breaks (and records) those under the radius floor.
// Returns the number broken. `stress_path`: along each bond's stress path (psc_corrode_along_path).
int corrode_bonds(Engine &engine, const PscParams &p, double dt, bool stress_path = false);

PscParams psc_params(const Material &m);

struct CreepControl {
  CreepScheme scheme;
  double equilibrium_ratio = 1e-4;  // the scheme's, or else the solver's (Simulation picks)
  std::int64_t max_equilibrium_steps = 50000;
  double duration = 0;  // s of creep time (infinite allowed with until_failure)
  bool until_failure = false;
  double fixed_step = 0;  // s; > 0 replaces the scheme's step choice by a fixed creep step
};

// The creep loop's own state between two creep steps: with the engine's state, all that run_hold needs to
// continue a hold bit-identically where it stopped (checkpoints, dem/checkpoint.h). Loop state that must
// survive a checkpoint lives here, not in run_hold's locals.
struct CreepLoopState {
  bool started = false;                    // false: run_hold starts a fresh hold and fills in the rest
  double start_creep_time = 0;             // s, engine.creep_time when the hold started
  std::int64_t start_steps = 0;            // engine.steps() when the hold started
  double dt = 0;                           // s, the last creep step the scheme chose
  int quiet = 0;                           // creep steps since dt last changed without a break
  bool first = true;                       // no creep step taken yet
  std::int64_t cracks_seen = 0;            // engine.crack_count() at the last step choice
  std::int64_t creep_steps = 0;            // creep steps taken in this hold
  std::int64_t longest_equilibration = 0;  // mechanical steps
  double last_step = 0;                    // s, the creep step taken last (0: none yet)
};

struct CreepHooks {
  std::function<void()> after_equilibrium;  // e.g. take a history sample
  std::function<bool()> stop_requested;     // polled once per creep step
  // Called at every creep-step boundary (before the stop poll): the loop state as it stands, from which
  // run_hold can continue (checkpoints).
  std::function<void(const CreepLoopState &)> at_step_boundary;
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
  bool runaway = false;     // Failed by CreepScheme::runaway_fraction, not by the failure_steps budget
  double failing_step = 0;  // s, the creep step after which equilibrium was lost (Failed only; 0: none)
};

// Runs one hold stage on the engine as it stands (its walls and servos are the caller's), advancing
// engine.creep_time. The loop of this header's comment. With `state`, the loop runs on it: a fresh state
// starts the hold, a started one (from a checkpoint, with the engine restored to the same boundary)
// continues it; it is left at the boundary where the loop ended.
CreepOutcome run_hold(Engine &engine, const PscParams &p, const CreepControl &control,
                      const CreepHooks &hooks, CreepLoopState *state = nullptr);

}  // namespace rockcreep::dem
