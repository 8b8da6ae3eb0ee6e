// What the FEM's forwarders throw when the engine's module cannot be used (fem/module.h); the entry points
// themselves are those of the fem/ headers, defined in coupling/fem_module.cc as forwarders into the module.
// The paths tried, in order: librockcreep_fem_module.so next to the running executable, then the one this
// build made; $ROCKCREEP_FEM_MODULE alone where it is set.
#pragma once

#include <stdexcept>

namespace rockcreep::coupling {

// The module could not be found, loaded, or is of another build. The message names the paths tried.
struct FemModuleError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace rockcreep::coupling
