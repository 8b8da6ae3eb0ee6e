// The FEM module's entry (fem/module.h): the table of the engine's entry points.
#include "fem/module.h"

namespace rockcreep::fem {
namespace {

ModuleApi make_api() {
  ModuleApi api;
  api.validate = [](const Config &c) { validate(c); };
  api.validate_structure = [](const StructureConfig &c) { validate(c); };
  api.run = &run;
  api.resume = &resume;
  api.world = &world;
  api.broadcast_from_root = &broadcast_from_root;
  api.abort_world = [](int code) { abort_world(code); };
  api.config_fingerprint = &config_fingerprint;
  api.checkpoint_header = &checkpoint_header;
  api.with_case_hash = &with_case_hash;
  api.write_checkpoint_file = &write_checkpoint_file;
  api.read_checkpoint_file = &read_checkpoint_file;
  api.run_material_point = &run_material_point;
  api.stage_kind_name = [](StructureStageKind k) { return to_string(k); };
  api.boundary_role_name = [](BoundaryRole r) { return to_string(r); };
  api.check_mesh_file = &check_mesh_file;
  api.run_opening = &run_opening;
  api.tao_least_squares = &tao_least_squares;
  return api;
}

}  // namespace
}  // namespace rockcreep::fem

extern "C" __attribute__((visibility("default"))) const rockcreep::fem::ModuleApi *
rockcreep_fem_module_api() {
  static const rockcreep::fem::ModuleApi api = rockcreep::fem::make_api();
  return &api;
}
