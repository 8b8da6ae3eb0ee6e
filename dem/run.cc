// Temporary: the engine lands in the next commits.
#include "dem/run.h"

namespace rockcreep::dem {

void validate(const Config &) {}
Packing generate_packing(const Config &, Observer &) { throw ConfigError("dem: engine not built yet"); }
Result run(const Config &, Observer &) { throw ConfigError("dem: engine not built yet"); }

}  // namespace rockcreep::dem
