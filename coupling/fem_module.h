// Where the FEM engine's module is found and whether it loads (fem/module.h); the entry points themselves
// are those of the fem/ headers, defined in coupling/fem_module.cc as forwarders into the module.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace rockcreep::coupling {

// The module could not be found, loaded, or is of another build. The message names the paths tried.
struct FemModuleError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The paths tried, in order: librockcreep_fem_module.so next to the running executable, then the one this
// build made; $ROCKCREEP_FEM_MODULE alone where it is set.
std::vector<std::filesystem::path> fem_module_candidates();

// Loads the module now (once per process) and returns its path; throws FemModuleError.
std::filesystem::path load_fem_module();

}  // namespace rockcreep::coupling
