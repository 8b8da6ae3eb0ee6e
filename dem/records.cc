#include "dem/records.h"

namespace rockcreep::dem {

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

const char *to_string(CrackMode m) { return m == CrackMode::Tensile ? "tensile" : "shear"; }

}  // namespace rockcreep::dem
