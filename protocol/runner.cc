#include "protocol/runner.h"

namespace rockcreep::protocol {

ProtocolOutcome run_protocol(const std::vector<Stage> &stages, Specimen &specimen, std::size_t first) {
  ProtocolOutcome out;
  out.next_stage = first;
  for (std::size_t k = first; k < stages.size(); ++k) {
    const StagePlan plan = plan_stage(stages[k], specimen.state());
    out.last = specimen.run_stage(k, stages[k], plan);
    if (ends_run(out.last)) return out;
    out.next_stage = k + 1;
  }
  return out;
}

}  // namespace rockcreep::protocol
