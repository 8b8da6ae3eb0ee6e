#include "dem/checkpoint.h"

#include <array>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "dem/genesis.h"
#include "io/atomic_file.h"
#include "io/byte_codec.h"

namespace rockcreep::dem {

namespace {

constexpr char kMagic[8] = {'R', 'C', 'K', 'D', 'E', 'M', 'C', 'P'};
constexpr std::uint32_t kByteOrderMark = 0x01020304u;
constexpr std::size_t kHeaderSize = 40;

// Types copied byte for byte: arithmetic types and structs of doubles without padding. A vector of them
// is written as one block.
template <class T>
constexpr bool kBlock = std::is_arithmetic_v<T> || std::is_same_v<T, Vec3> || std::is_same_v<T, BondState> ||
                        std::is_same_v<T, std::array<int, 2>>;
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 is written as three doubles");
static_assert(sizeof(BondState) == 14 * sizeof(double),
              "BondState is written byte for byte: a new member must be a double (or update this codec)");
static_assert(sizeof(std::array<int, 2>) == 2 * sizeof(int));

// ---- Encoding: one `fields` function per struct serves both directions (Writer and Reader) ----------------

class Writer : public io::ByteWriter {
 public:
  template <class T>
  void operator()(const T &v) {
    if constexpr (std::is_enum_v<T>) {
      const std::int32_t e = static_cast<std::int32_t>(v);
      block(&e, 1);
    } else if constexpr (kBlock<T>) {
      block(&v, 1);
    } else {
      fields(*this, v);
    }
  }
  void operator()(const std::string &s) { string(s); }
  template <class T>
  void operator()(const std::vector<T> &v) {
    length(v.size());
    if constexpr (kBlock<T>) {
      block(v.data(), v.size());
    } else {
      for (const T &e : v) (*this)(e);
    }
  }
  template <class A, class B>
  void operator()(const std::pair<A, B> &p) {
    (*this)(p.first), (*this)(p.second);
  }
};

class Reader : public io::ByteReader<CheckpointError> {
 public:
  using ByteReader::ByteReader;

  template <class T>
  void operator()(T &v) {
    if constexpr (std::is_same_v<T, bool>) {
      std::uint8_t b = 0;
      block(&b, 1);
      if (b > 1) throw CheckpointError("corrupt: a flag is neither 0 nor 1");
      v = b != 0;
    } else if constexpr (std::is_enum_v<T>) {
      std::int32_t e = 0;
      block(&e, 1);
      v = static_cast<T>(e);
    } else if constexpr (kBlock<T>) {
      block(&v, 1);
    } else {
      fields(*this, v);
    }
  }
  void operator()(std::string &s) { string(s); }
  template <class T>
  void operator()(std::vector<T> &v) {
    v.resize(length(kBlock<T> ? sizeof(T) : 1));
    if constexpr (kBlock<T>) {
      block(v.data(), v.size());
    } else {
      for (T &e : v) (*this)(e);
    }
  }
  template <class A, class B>
  void operator()(std::pair<A, B> &p) {
    (*this)(p.first), (*this)(p.second);
  }
};

// Every codec line reads io(x.<field>): coupling_Checkpoint.CodecsNameEveryField checks that each field of
// these structs appears so, and so catches a field added later without its line here.
template <class IO, class T>
void fields(IO &io, T &r, std::enable_if_t<std::is_same_v<std::remove_const_t<T>, Material>, int> = 0) {
  io(r.density), io(r.radius_min), io(r.radius_ratio), io(r.contact_modulus), io(r.contact_kratio);
  io(r.friction), io(r.platen_friction), io(r.lateral_wall_friction), io(r.bond_modulus), io(r.bond_kratio);
  io(r.bond_radius_multiplier), io(r.bond_tensile_strength), io(r.bond_shear_strength);
  io(r.bond_tensile_strength_sd), io(r.bond_shear_strength_sd), io(r.bond_strength_truncation);
  io(r.bond_friction_angle);
  io(r.psc_beta1), io(r.psc_beta2), io(r.psc_activation_stress), io(r.reference_ucs);
}

template <class IO, class T>
void fields(IO &io, T &r, std::enable_if_t<std::is_same_v<std::remove_const_t<T>, Crack>, int> = 0) {
  io(r.time), io(r.creep_time), io(r.position), io(r.normal), io(r.mode), io(r.bond_radius), io(r.stage);
  io(r.ball_i), io(r.ball_j);
}

template <class IO, class T>
void fields(IO &io, T &r, std::enable_if_t<std::is_same_v<std::remove_const_t<T>, HistorySample>, int> = 0) {
  io(r.step), io(r.time), io(r.creep_time), io(r.stage), io(r.axial_stress), io(r.confining_stress);
  io(r.axial_strain), io(r.lateral_strain), io(r.volumetric_strain), io(r.cracks_tensile), io(r.cracks_shear);
  io(r.unbalanced_ratio), io(r.kinetic_energy), io(r.strain_energy);
}

template <class IO, class T>
void fields(IO &io, T &r, std::enable_if_t<std::is_same_v<std::remove_const_t<T>, Snapshot>, int> = 0) {
  io(r.time), io(r.stage), io(r.centers), io(r.velocities), io(r.radii), io(r.bonds), io(r.bond_radii);
  io(r.cracks);
}

template <class IO, class T>
void fields(IO &io, T &r,
            std::enable_if_t<std::is_same_v<std::remove_const_t<T>, CrackGrowthPoint>, int> = 0) {
  io(r.fraction), io(r.tensile), io(r.shear);
}

template <class IO, class T>
void fields(IO &io, T &r, std::enable_if_t<std::is_same_v<std::remove_const_t<T>, Result>, int> = 0) {
  io(r.status), io(r.balls), io(r.bonds_installed), io(r.floaters_grown), io(r.floaters_removed);
  io(r.floater_growth), io(r.porosity), io(r.porosity_interior), io(r.coordination), io(r.bond_coordination);
  io(r.timestep), io(r.peak_axial_stress), io(r.axial_strain_at_peak), io(r.confining_stress);
  io(r.youngs_modulus), io(r.poisson_ratio), io(r.time_to_failure), io(r.creep_steps);
  io(r.creep_mechanical_steps), io(r.min_axial_strain_rate), io(r.secondary_axial_strain_rate);
  io(r.min_lateral_strain_rate), io(r.secondary_lateral_strain_rate), io(r.crack_growth);
  io(r.creep_cracks_before_collapse), io(r.creep_cracks_tensile_before_collapse);
  io(r.creep_cracks_shear_before_collapse), io(r.collapse_cracks_tensile), io(r.collapse_cracks_shear);
  io(r.cracks_tensile), io(r.cracks_shear);
  io(r.steps), io(r.mechanical_time), io(r.wall_time);
}

template <class IO, class T>
void fields(IO &io, T &r, std::enable_if_t<std::is_same_v<std::remove_const_t<T>, CreepLoopState>, int> = 0) {
  io(r.started), io(r.start_creep_time), io(r.start_steps), io(r.dt), io(r.quiet), io(r.first);
  io(r.cracks_seen), io(r.creep_steps), io(r.longest_equilibration), io(r.last_step);
}

template <class IO, class T>
void fields(IO &io, T &r,
            std::enable_if_t<std::is_same_v<std::remove_const_t<T>, SimulationState>, int> = 0) {
  io(r.next_stage), io(r.in_hold), io(r.creep), io(r.hold_first_sample), io(r.result), io(r.cracks);
  io(r.samples), io(r.snapshots), io(r.sigma3), io(r.h0), io(r.r0), io(r.lateral_r0), io(r.area0);
  io(r.gauge), io(r.gauge_rho0), io(r.wall_time);
}

template <class IO, class T>
void fields(IO &io, T &r, std::enable_if_t<std::is_same_v<std::remove_const_t<T>, Platen>, int> = 0) {
  io(r.active), io(r.z), io(r.velocity), io(r.force), io(r.stiffness), io(r.contacts);
}

template <class IO, class T>
void fields(IO &io, T &r, std::enable_if_t<std::is_same_v<std::remove_const_t<T>, LateralWall>, int> = 0) {
  io(r.active), io(r.radius), io(r.velocity), io(r.force), io(r.stiffness), io(r.contacts);
}

template <class IO, class T>
void fields(IO &io, T &r, std::enable_if_t<std::is_same_v<std::remove_const_t<T>, Servo>, int> = 0) {
  io(r.enabled), io(r.target_stress);
}

template <class IO, class T>
void fields(IO &io, T &r, std::enable_if_t<std::is_same_v<std::remove_const_t<T>, Walls>, int> = 0) {
  io(r.bottom), io(r.top), io(r.lateral), io(r.bottom_servo), io(r.top_servo), io(r.lateral_servo);
}

template <class IO, class T>
void fields(IO &io, T &r, std::enable_if_t<std::is_same_v<std::remove_const_t<T>, BondParams>, int> = 0) {
  io(r.kn_per_area), io(r.ks_per_area), io(r.tensile_strength), io(r.shear_strength), io(r.friction_tan);
}

// The specimen, genesis and the solver's mechanical keys: what both fingerprints below share, in this order.
void specimen_genesis_solver_fields(Writer &io, const Config &c) {
  const Specimen &s = c.specimen;
  io(s.diameter), io(s.height), io(s.resolution_scale), io(s.seed), io(s.packing.has_value());
  if (s.packing) io(s.packing->centers), io(s.packing->radii);
  const Genesis &g = c.genesis;
  io(g.target_porosity), io(g.initial_radius_factor), io(g.isotropic_stress), io(g.isotropic_tolerance);
  io(g.bond_gap_tolerance), io(g.min_contacts), io(g.floaters), io(g.floater_max_growth), io(g.max_steps);
  io(g.isotropic_ratio), io(g.floater_count), io(kGenesisRevision);
  io(g.contact_modulus), io(g.contact_kratio);
  const Solver &v = c.solver;
  io(v.timestep_safety), io(v.fixed_timestep), io(v.local_damping), io(v.density_scale), io(v.skin_factor);
  io(v.sample_interval), io(v.equilibrium_ratio), io(v.average_ratio), io(v.servo_gain);
  io(v.servo_max_velocity);
}

// What the bonded specimen depends on (see specimen_fingerprint): config_fingerprint's fields less the
// PSC parameters, the reference UCS, the creep, ramp and run-control keys, the protocol and the output.
void specimen_fields(Writer &io, const Config &c) {
  const Material &m = c.material;
  io(m.density), io(m.radius_min), io(m.radius_ratio), io(m.contact_modulus), io(m.contact_kratio);
  io(m.friction), io(m.platen_friction), io(m.lateral_wall_friction), io(m.bond_modulus), io(m.bond_kratio);
  io(m.bond_radius_multiplier), io(m.bond_tensile_strength), io(m.bond_shear_strength);
  io(m.bond_tensile_strength_sd), io(m.bond_shear_strength_sd), io(m.bond_strength_truncation);
  io(m.bond_friction_angle);
  specimen_genesis_solver_fields(io, c);
  io(confines_first(c));
}

// The configuration's fingerprint: every field that can change a result (not: threads, checkpoint_interval,
// max_wall_time; see config_fingerprint).
void fingerprint_fields(Writer &io, const Config &c) {
  io(c.material);
  specimen_genesis_solver_fields(io, c);
  const Solver &v = c.solver;
  io(v.creep_scheme), io(v.creep_max_equilibrium_steps), io(v.creep_fixed_step), io(v.ramp_strain_rate);
  io(static_cast<std::uint64_t>(c.protocol.size()));
  for (const Stage &t : c.protocol) {
    io(t.kind), io(t.name), io(t.confining_pressure), io(t.axial_strain_rate), io(t.target_axial_stress);
    io(t.stress_rate), io(t.duration), io(t.until_failure), io(t.post_peak_fraction), io(t.max_axial_strain);
  }
  io(c.output.snapshot_count);
}

template <class T>
T get(const std::string &bytes, std::size_t at) {
  T v;
  std::memcpy(&v, bytes.data() + at, sizeof v);
  return v;
}

}  // namespace

// ---- The engine -------------------------------------------------------------------------------------

// Engine's friend: its whole trajectory-relevant state, in one order for both directions. Derived data
// (the per-ball interaction index) is rebuilt; scratch (pending breaks, per-thread buffers), the thread
// count and the crack callback are not state.
struct EngineStateCodec {
  template <class IO, class E>
  static void fields(IO &io, E &e) {
    io(e.mat_), io(e.bond_);
    auto &b = e.balls_;
    io(b.x), io(b.v), io(b.w), io(b.force), io(b.torque), io(b.radius), io(b.mass), io(b.inertia), io(b.id);
    auto &k = e.inter_;
    io(k.i), io(k.j), io(k.shear_force), io(k.normal_force), io(k.bonded), io(k.bond), io(k.force);
    io(k.torque_i), io(k.torque_j);
    io(e.walls_);
    io(e.dt_), io(e.time_), io(e.steps_), io(e.density_scale_), io(e.skin_), io(e.need_rebuild_);
    io(e.x_at_build_), io(e.radius_growth_), io(e.forces_valid_);
    for (int w = 0; w < 3; ++w) io(e.wall_shear_[w]), io(e.wall_normal_[w]), io(e.wall_kn_[w]);
    io(e.cracks_), io(e.external_forces), io(e.creep_time), io(e.platen_area), io(e.stage);
  }

  static void check(const Engine &e) {
    const std::size_t n = e.balls_.x.size(), m = e.inter_.i.size();
    const auto &b = e.balls_;
    bool ok = b.v.size() == n && b.w.size() == n && b.force.size() == n && b.torque.size() == n &&
              b.radius.size() == n && b.mass.size() == n && b.inertia.size() == n && b.id.size() == n;
    const auto &k = e.inter_;
    ok = ok && k.j.size() == m && k.shear_force.size() == m && k.normal_force.size() == m &&
         k.bonded.size() == m && k.bond.size() == m && k.force.size() == m && k.torque_i.size() == m &&
         k.torque_j.size() == m;
    for (std::size_t q = 0; ok && q < m; ++q)
      ok = k.i[q] >= 0 && k.i[q] < k.j[q] && static_cast<std::size_t>(k.j[q]) < n;
    for (int w = 0; w < 3; ++w)
      ok = ok && e.wall_shear_[w].size() == n && e.wall_normal_[w].size() == n && e.wall_kn_[w].size() == n;
    ok = ok && (e.x_at_build_.empty() || e.x_at_build_.size() == n);
    for (const auto &f : e.external_forces) ok = ok && f.first >= 0 && static_cast<std::size_t>(f.first) < n;
    if (!ok) throw CheckpointError("corrupt: the engine state is inconsistent");
  }

  static void restore(Engine &engine, const std::string &state) {
    Engine e = engine;  // the thread count, callback and settings stay; the state is replaced
    e.logical_.clear(), e.stored_at_.clear();  // a checkpoint is stored in its logical order
    Reader r(state.data(), state.size());
    fields(r, e);
    if (!r.at_end()) throw CheckpointError("corrupt: the engine state has trailing bytes");
    check(e);
    e.build_ball_index();
    engine = std::move(e);
  }
};

std::string save_engine(const Engine &engine) {
  if (engine.reordered()) throw std::logic_error("save_engine: restore_order() first");
  Writer w;
  EngineStateCodec::fields(w, engine);
  return std::move(w.out);
}

void restore_engine(Engine &engine, const std::string &state) { EngineStateCodec::restore(engine, state); }

// ---- Hashes -----------------------------------------------------------------------------------------

std::uint64_t fnv1a64(const void *data, std::size_t size, std::uint64_t h) {
  const auto *p = static_cast<const unsigned char *>(data);
  for (std::size_t i = 0; i < size; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

std::uint64_t config_fingerprint(const Config &config) {
  Writer w;
  fingerprint_fields(w, config);
  return fnv1a64(w.out.data(), w.out.size());
}

// ---- The file ---------------------------------------------------------------------------------------

namespace {

// Header (magic, version, byte-order mark, two ids, body size), body, checksum: see checkpoint.h.
std::string frame(const char (&magic)[8], std::uint64_t id0, std::uint64_t id1, const std::string &body) {
  Writer w;
  w.block(magic, sizeof magic);
  w(kCheckpointVersion), w(kByteOrderMark), w(id0), w(id1);
  w(static_cast<std::uint64_t>(body.size()));
  w.out += body;
  w(fnv1a64(w.out.data(), w.out.size()));
  return std::move(w.out);
}

// Checks the frame; returns a reader of the body. `what` names the kind of file in errors.
Reader unframe(const std::string &bytes, const char (&magic)[8], const char *what) {
  if (bytes.size() < kHeaderSize || std::memcmp(bytes.data(), magic, sizeof magic) != 0) {
    if (bytes.size() >= sizeof magic && std::memcmp(bytes.data(), magic, sizeof magic) != 0)
      throw CheckpointError(std::string("not a rockcreep DEM ") + what + " (wrong magic number)");
    throw CheckpointError("truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the header");
  }
  const auto version = get<std::uint32_t>(bytes, 8);
  if (version != kCheckpointVersion)
    throw CheckpointError("format version " + std::to_string(version) + "; this rockcreep reads version " +
                          std::to_string(kCheckpointVersion));
  if (get<std::uint32_t>(bytes, 12) != kByteOrderMark)
    throw CheckpointError("written on a machine of another byte order");
  const auto body_size = get<std::uint64_t>(bytes, 32);
  const std::uint64_t expected = kHeaderSize + body_size + sizeof(std::uint64_t);
  if (body_size > bytes.size() || bytes.size() != expected)
    throw CheckpointError("truncated or padded: " + std::to_string(bytes.size()) +
                          " bytes, the header says " + std::to_string(expected));
  const std::size_t sum_at = bytes.size() - sizeof(std::uint64_t);
  if (fnv1a64(bytes.data(), sum_at) != get<std::uint64_t>(bytes, sum_at))
    throw CheckpointError("corrupt: checksum mismatch");
  return Reader(bytes.data() + kHeaderSize, body_size);
}

constexpr char kSpecimenMagic[8] = {'R', 'C', 'K', 'D', 'E', 'M', 'S', 'P'};

}  // namespace

std::string encode_checkpoint(const Checkpoint &c) {
  Writer body;
  body(c.simulation);
  body(c.engine);
  return frame(kMagic, c.config_fingerprint, c.case_hash, body.out);
}

Checkpoint decode_checkpoint(const std::string &bytes) {
  Reader r = unframe(bytes, kMagic, "checkpoint");
  Checkpoint c;
  c.config_fingerprint = get<std::uint64_t>(bytes, 16);
  c.case_hash = get<std::uint64_t>(bytes, 24);
  r(c.simulation);
  r(c.engine);
  if (!r.at_end()) throw CheckpointError("corrupt: trailing bytes after the state");
  return c;
}

std::uint64_t specimen_fingerprint(const Config &config) {
  Writer w;
  specimen_fields(w, config);
  return fnv1a64(w.out.data(), w.out.size());
}

std::string encode_specimen(const BondedSpecimen &s) {
  Writer body;
  body(s.result);
  body(s.cracks);
  body(s.log);
  body(s.engine);
  return frame(kSpecimenMagic, s.key, 0, body.out);
}

BondedSpecimen decode_specimen(const std::string &bytes) {
  Reader r = unframe(bytes, kSpecimenMagic, "specimen");
  BondedSpecimen s;
  s.key = get<std::uint64_t>(bytes, 16);
  r(s.result);
  r(s.cracks);
  r(s.log);
  r(s.engine);
  if (!r.at_end()) throw CheckpointError("corrupt: trailing bytes after the specimen");
  return s;
}

void write_checkpoint(const std::filesystem::path &path, const Checkpoint &checkpoint) {
  io::write_file_atomically(path, encode_checkpoint(checkpoint));
}

Checkpoint read_checkpoint(const std::filesystem::path &path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path.string() + ": cannot read the checkpoint");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw CheckpointError(path.string() + ": cannot read the checkpoint");
  try {
    return decode_checkpoint(s.str());
  } catch (const CheckpointError &e) {
    throw CheckpointError(path.string() + ": " + e.what());
  }
}

}  // namespace rockcreep::dem
