#include "coupling/version.h"

#ifndef ROCKCREEP_VERSION
#error "ROCKCREEP_VERSION must be defined by the build (coupling/CMakeLists.txt)"
#endif

namespace rockcreep::coupling {
const char *version() { return ROCKCREEP_VERSION; }
const char *build_id() {
  return
#include "build_id.inc"
      ;
}
}  // namespace rockcreep::coupling
