// The FEM checkpoint file: fingerprint, frame and atomic file writes (fem/checkpoint.h). The state inside
// is the cylinder's (fem/cylinder_checkpoint.cc).
#include "fem/checkpoint.h"

#include <cstring>
#include <fstream>
#include <sstream>

#include "fem/checkpoint_codec.h"
#include "io/atomic_file.h"

namespace rockcreep::fem {

namespace {

constexpr char kMagic[8] = {'R', 'C', 'K', 'F', 'E', 'M', 'C', 'P'};
constexpr std::uint32_t kByteOrderMark = 0x01020304u;
constexpr std::size_t kHeaderSize = 48;

std::uint64_t fnv1a64(const void *data, std::size_t size, std::uint64_t h = 0xcbf29ce484222325ull) {
  const auto *p = static_cast<const unsigned char *>(data);
  for (std::size_t i = 0; i < size; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

template <class T>
T get(const std::string &bytes, std::size_t at) {
  T v;
  std::memcpy(&v, bytes.data() + at, sizeof v);
  return v;
}

}  // namespace

std::uint64_t config_fingerprint(const Config &c) {
  detail::Writer w;
  const Material &m = c.material;
  w(m.youngs_modulus), w(m.poisson_ratio), w(m.reference_ucs), w(m.stress_law), w(m.creep_rate);
  w(m.stress_sensitivity), w(m.creep_exponent), w(m.creep_threshold), w(m.pressure_sensitivity);
  w(m.dilatancy), w(m.primary_modulus), w(m.primary_viscosity), w(m.damage_law), w(m.damage_rate);
  w(m.damage_exponent), w(m.damage_power), w(m.critical_damage), w(m.damage_enabled), w(m.nonlocal_length);
  const Mesh &g = c.mesh;
  w(g.diameter), w(g.height), w(g.refinements), w(g.degree), w(g.bonded_ends), w(g.axial_subdivisions);
  w(g.shape), w(g.lateral_subdivisions), w(g.platen_friction), w(g.rigid_platens);
  const Solver &s = c.solver;
  w(s.initial_timestep), w(s.max_timestep), w(s.max_inelastic_increment), w(s.max_damage_increment);
  w(s.newton_tolerance), w(s.max_newton_iterations), w(s.max_time), w(s.min_timestep);
  w(s.min_steps_per_ramp), w(s.linear_tolerance), w(s.stable_strain_rate), w(s.field_output_every);
  w(s.failure_strain_rate), w(s.time_integration);
  w(static_cast<std::uint64_t>(c.protocol.size()));
  for (const Stage &t : c.protocol) {
    w(t.kind), w(t.name), w(t.confining_pressure), w(t.axial_strain_rate), w(t.target_axial_stress);
    w(t.stress_rate), w(t.duration), w(t.until_failure), w(t.post_peak_fraction), w(t.max_axial_strain);
  }
  w(c.damage_threshold);
  return fnv1a64(w.out.data(), w.out.size());
}

namespace detail {

std::string frame_checkpoint(std::uint64_t fingerprint, std::uint64_t case_hash, std::uint64_t ranks,
                             const std::string &body) {
  Writer w;
  w.block(kMagic, sizeof kMagic);
  w(kCheckpointVersion), w(kByteOrderMark), w(fingerprint), w(case_hash), w(ranks);
  w(static_cast<std::uint64_t>(body.size()));
  w.out += body;
  w(fnv1a64(w.out.data(), w.out.size()));
  return std::move(w.out);
}

std::string checkpoint_body(const std::string &bytes) {
  return bytes.substr(kHeaderSize, bytes.size() - kHeaderSize - sizeof(std::uint64_t));
}

}  // namespace detail

CheckpointHeader checkpoint_header(const std::string &bytes) {
  if (bytes.size() >= sizeof kMagic && std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw CheckpointError("not a rockcreep FEM checkpoint (wrong magic number)");
  if (bytes.size() < kHeaderSize + sizeof(std::uint64_t))
    throw CheckpointError("truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the header");
  const auto version = get<std::uint32_t>(bytes, 8);
  if (version != kCheckpointVersion)
    throw CheckpointError("format version " + std::to_string(version) + "; this rockcreep reads version " +
                          std::to_string(kCheckpointVersion));
  if (get<std::uint32_t>(bytes, 12) != kByteOrderMark)
    throw CheckpointError("written on a machine of another byte order");
  const auto body_size = get<std::uint64_t>(bytes, 40);
  const std::uint64_t expected = kHeaderSize + body_size + sizeof(std::uint64_t);
  if (body_size > bytes.size() || bytes.size() != expected)
    throw CheckpointError("truncated or padded: " + std::to_string(bytes.size()) +
                          " bytes, the header says " + std::to_string(expected));
  const std::size_t sum_at = bytes.size() - sizeof(std::uint64_t);
  if (fnv1a64(bytes.data(), sum_at) != get<std::uint64_t>(bytes, sum_at))
    throw CheckpointError("corrupt: checksum mismatch");
  CheckpointHeader h;
  h.config_fingerprint = get<std::uint64_t>(bytes, 16);
  h.case_hash = get<std::uint64_t>(bytes, 24);
  h.ranks = get<std::uint64_t>(bytes, 32);
  return h;
}

std::string with_case_hash(std::string bytes, std::uint64_t case_hash) {
  const CheckpointHeader h = checkpoint_header(bytes);
  return detail::frame_checkpoint(h.config_fingerprint, case_hash, h.ranks, detail::checkpoint_body(bytes));
}

void write_checkpoint_file(const std::filesystem::path &path, const std::string &bytes) {
  io::write_file_atomically(path, bytes);
}

std::string read_checkpoint_file(const std::filesystem::path &path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path.string() + ": cannot read the checkpoint");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw CheckpointError(path.string() + ": cannot read the checkpoint");
  try {
    checkpoint_header(s.str());
  } catch (const CheckpointError &e) {
    throw CheckpointError(path.string() + ": " + e.what());
  }
  return s.str();
}

}  // namespace rockcreep::fem
