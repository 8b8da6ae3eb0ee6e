// The FEM engine as a loadable module (librockcreep_fem_module.so, built next to the rockcreep executable).
//
// deal.II and what it links (PETSc, Trilinos, p4est, ...) take the dynamic loader a good fraction of a
// second to bind in every process that links them. The command line and coupling/ therefore do not link
// the FEM: coupling/fem_module.cc defines the entry points of fem/run.h, fem/checkpoint.h,
// fem/material_point.h, fem/structure.h and fem/tao_least_squares.h as forwarders that load this module
// on first use (dlopen) and call through the table below. A DEM run, a study of DEM cases or `check` of a
// DEM case never loads it. The module exports only rockcreep_fem_module_api; everything else in it is
// local, so its own calls never reach the forwarders.
//
// The table is tied to the headers it was built from: abi and the sizes of the configuration structs are
// compared when the module is loaded, and a module of another build is refused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "fem/checkpoint.h"
#include "fem/config.h"
#include "fem/material_point.h"
#include "fem/records.h"
#include "fem/run.h"
#include "fem/structure.h"
#include "fem/tao_least_squares.h"

namespace rockcreep::fem {

// Raised by one with every change of ModuleApi's members or of a signature in it.
constexpr std::uint32_t kModuleAbi = 1;

struct ModuleApi {
  std::uint32_t abi = kModuleAbi;
  std::size_t config_size = sizeof(Config);
  std::size_t structure_config_size = sizeof(StructureConfig);
  std::size_t result_size = sizeof(Result);
  std::size_t structure_result_size = sizeof(StructureResult);

  void (*validate)(const Config &) = nullptr;
  void (*validate_structure)(const StructureConfig &) = nullptr;
  Result (*run)(const Config &, Observer &) = nullptr;
  Result (*resume)(const Config &, Observer &, const std::string &) = nullptr;
  World (*world)() = nullptr;
  bool (*broadcast_from_root)(bool) = nullptr;
  void (*abort_world)(int) = nullptr;

  std::uint64_t (*config_fingerprint)(const Config &) = nullptr;
  CheckpointHeader (*checkpoint_header)(const std::string &) = nullptr;
  std::string (*with_case_hash)(std::string, std::uint64_t) = nullptr;
  void (*write_checkpoint_file)(const std::filesystem::path &, const std::string &) = nullptr;
  std::string (*read_checkpoint_file)(const std::filesystem::path &) = nullptr;

  Result (*run_material_point)(const Config &, Observer &, const MaterialPointOptions &) = nullptr;

  const char *(*stage_kind_name)(StructureStageKind) = nullptr;
  const char *(*boundary_role_name)(BoundaryRole) = nullptr;
  MeshFileInfo (*check_mesh_file)(const StructureConfig &) = nullptr;
  StructureResult (*run_opening)(const StructureConfig &, StructureObserver &) = nullptr;

  TaoLeastSquaresResult (*tao_least_squares)(
      const std::function<void(const std::vector<double> &, std::vector<double> &)> &,
      const std::vector<double> &, const std::vector<double> &, const std::vector<double> &, int,
      const TaoLeastSquaresOptions &,
      const std::function<void(int, double, const std::vector<double> &)> &) = nullptr;
};

}  // namespace rockcreep::fem

// The module's one exported symbol: the table, filled with the engine's functions.
extern "C" const rockcreep::fem::ModuleApi *rockcreep_fem_module_api();
#define ROCKCREEP_FEM_MODULE_ENTRY "rockcreep_fem_module_api"
