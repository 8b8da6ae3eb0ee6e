// The rockcreep version (PROJECT_VERSION of the top-level CMakeLists.txt).
#pragma once

namespace rockcreep::coupling {
const char *version();
}
