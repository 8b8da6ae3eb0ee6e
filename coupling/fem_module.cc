// The FEM's entry points as forwarders into librockcreep_fem_module.so (fem/module.h), loaded on first use.
#include "coupling/fem_module.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "fem/module.h"

#ifndef ROCKCREEP_FEM_MODULE_PATH
#error "ROCKCREEP_FEM_MODULE_PATH must name the module this build makes"
#endif

namespace fs = std::filesystem;

namespace rockcreep::coupling {

namespace {

constexpr const char *kModuleFile = "librockcreep_fem_module.so";

struct Loaded {
  const fem::ModuleApi *api = nullptr;
  fs::path path;
  std::string error;  // why nothing loaded
};

fs::path executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

// Checks that the module was built from these headers; returns what differs, or "".
std::string mismatch(const fem::ModuleApi &a) {
  const fem::ModuleApi here;
  std::ostringstream s;
  if (a.abi != here.abi)
    s << "interface version " << a.abi << " (this program: " << here.abi << ")";
  else if (a.config_size != here.config_size || a.structure_config_size != here.structure_config_size ||
           a.result_size != here.result_size || a.structure_result_size != here.structure_result_size)
    s << "configuration layouts of another build";
  return s.str();
}

std::vector<fs::path> fem_module_candidates() {
  std::vector<fs::path> c;
  if (const char *env = std::getenv("ROCKCREEP_FEM_MODULE"); env && *env) return {fs::path(env)};
  if (const fs::path dir = executable_dir(); !dir.empty()) c.push_back(dir / kModuleFile);
  c.emplace_back(ROCKCREEP_FEM_MODULE_PATH);
  return c;
}

Loaded load() {
  Loaded out;
  std::ostringstream why;
  for (const fs::path &p : fem_module_candidates()) {
    std::error_code ec;
    if (!fs::exists(p, ec)) {
      why << "\n  " << p.string() << ": not found";
      continue;
    }
    void *handle = dlopen(p.c_str(), RTLD_LAZY | RTLD_LOCAL);
    if (!handle) {
      const char *e = dlerror();
      why << "\n  " << p.string() << ": " << (e ? e : "dlopen failed");
      continue;
    }
    auto entry = reinterpret_cast<const fem::ModuleApi *(*)()>(dlsym(handle, ROCKCREEP_FEM_MODULE_ENTRY));
    if (!entry) {
      why << "\n  " << p.string() << ": no " << ROCKCREEP_FEM_MODULE_ENTRY << " in it";
      dlclose(handle);
      continue;
    }
    const fem::ModuleApi *api = entry();
    if (const std::string m = mismatch(*api); !m.empty()) {
      why << "\n  " << p.string() << ": " << m;
      dlclose(handle);
      continue;
    }
    out.api = api;
    out.path = p;
    return out;
  }
  out.error = "the FEM engine's module could not be loaded (ROCKCREEP_FEM_MODULE may name " +
              std::string(kModuleFile) + " of this build):" + why.str();
  return out;
}

const Loaded &loaded() {
  static const Loaded l = load();
  return l;
}

const fem::ModuleApi &api() {
  const Loaded &l = loaded();
  if (!l.api) throw FemModuleError(l.error);
  return *l.api;
}

}  // namespace

}  // namespace rockcreep::coupling

// The fem/ headers' entry points, forwarded.
namespace rockcreep::fem {

using coupling::api;

void validate(const Config &c) { api().validate(c); }
void validate(const StructureConfig &c) { api().validate_structure(c); }
Result run(const Config &c, Observer &o) { return api().run(c, o); }
Result resume(const Config &c, Observer &o, const std::string &k) { return api().resume(c, o, k); }
World world() { return api().world(); }
bool broadcast_from_root(bool v) { return api().broadcast_from_root(v); }
void abort_world(int code) {
  api().abort_world(code);
  std::abort();
}
std::uint64_t config_fingerprint(const Config &c) { return api().config_fingerprint(c); }
CheckpointHeader checkpoint_header(const std::string &b) { return api().checkpoint_header(b); }
std::string with_case_hash(std::string b, std::uint64_t h) { return api().with_case_hash(std::move(b), h); }
void write_checkpoint_file(const std::filesystem::path &p, const std::string &b) {
  api().write_checkpoint_file(p, b);
}
std::string read_checkpoint_file(const std::filesystem::path &p) { return api().read_checkpoint_file(p); }
Result run_material_point(const Config &c, Observer &o, const MaterialPointOptions &opt) {
  return api().run_material_point(c, o, opt);
}
const char *to_string(StructureStageKind k) { return api().stage_kind_name(k); }
const char *to_string(BoundaryRole r) { return api().boundary_role_name(r); }
MeshFileInfo check_mesh_file(const StructureConfig &c) { return api().check_mesh_file(c); }
StructureResult run_opening(const StructureConfig &c, StructureObserver &o) {
  return api().run_opening(c, o);
}
TaoLeastSquaresResult tao_least_squares(
    const std::function<void(const std::vector<double> &, std::vector<double> &)> &residual,
    const std::vector<double> &x0, const std::vector<double> &lower, const std::vector<double> &upper, int m,
    const TaoLeastSquaresOptions &options,
    const std::function<void(int, double, const std::vector<double> &)> &on_iteration) {
  return api().tao_least_squares(residual, x0, lower, upper, m, options, on_iteration);
}

}  // namespace rockcreep::fem
