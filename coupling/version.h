// The rockcreep version (PROJECT_VERSION of the top-level CMakeLists.txt) and the build's identity.
#pragma once

namespace rockcreep::coupling {
const char *version();
// The source this binary was built from ("git <commit>", with "+dirty.<hash of the difference>" when the
// work tree differed from it; "unknown source" outside git) and its compiler and flags (cmake/BuildId.cmake).
const char *build_id();
}  // namespace rockcreep::coupling
