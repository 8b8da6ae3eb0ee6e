// The stage runner: drives an engine's specimen through a protocol, planning each stage from the state
// the one before left (plan.h), so that every engine runs the same programme by the same rules.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include "protocol/monitor.h"
#include "protocol/plan.h"

namespace rockcreep::protocol {

// What an engine's specimen offers the runner.
class Specimen {
 public:
  virtual ~Specimen() = default;
  // The state now: the stresses the boundaries apply (not the measured ones) and the axial strain.
  virtual SpecimenState state() const = 0;
  // Runs stage `index` as `plan` says, to its end; says how it ended (NextStage when it ran its course).
  virtual StageEnd run_stage(std::size_t index, const Stage &stage, const StagePlan &plan) = 0;
};

// A Specimen made of an engine's two callables: State() -> SpecimenState, and
// Run(index, stage, plan) -> StageEnd (the engine's loop over one stage).
template <class State, class Run>
class SpecimenOf : public Specimen {
 public:
  SpecimenOf(State state, Run run) : state_(std::move(state)), run_(std::move(run)) {}
  SpecimenState state() const override { return state_(); }
  StageEnd run_stage(std::size_t index, const Stage &stage, const StagePlan &plan) override {
    return run_(index, stage, plan);
  }

 private:
  State state_;
  Run run_;
};
template <class State, class Run>
SpecimenOf<State, Run> specimen_of(State state, Run run) {
  return SpecimenOf<State, Run>(std::move(state), std::move(run));
}

struct ProtocolOutcome {
  std::size_t next_stage = 0;           // the first stage not run to its end
  StageEnd last = StageEnd::NextStage;  // how the last stage run ended
};

// Runs stages[first..] in order until one ends the run (ends_run) or all have run.
ProtocolOutcome run_protocol(const std::vector<Stage> &stages, Specimen &specimen, std::size_t first = 0);

}  // namespace rockcreep::protocol
