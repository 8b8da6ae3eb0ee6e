// rockcreep's side of scripts/bench_peers.sh: builds the case's bonded specimen from an exported packing
// (`rockcreep pack`), writes it out for the peer codes (Yade, ESyS-Particle) and times rockcreep crushing it.
//
//   peers_rockcreep CASE.yaml PACKING.csv --out DIR [--steps N] [--warmup W] [--threads 1,2] [--rate R]
//                   [--reuse]
//
// The packing is the one `rockcreep pack CASE` writes (genesis steps 1-2); genesis steps 3-5 (isotropic
// stress, floaters, bonds) run here exactly as in `rockcreep run` on that packing. Written to DIR:
//   specimen.csv  id,x_m,y_m,z_m,radius_m        the bonded specimen's balls (id = row)
//   bonds.csv     i,j,gap_m                      its parallel bonds (rows of specimen.csv; gap < 0: overlap)
//   setup.json    time step, material, platens, strain rate, steps: what the peers must match
//   engine.state  the engine after genesis (dem/checkpoint.h's save_engine): --reuse restores it instead of
//                 running genesis again (minutes), so later rounds time the very same specimen
// Then, per thread count: a copy of the specimen with the lateral wall removed, the platens moving together
// at the axial strain rate R (1/s, both platens: each at R H / 2), W warm-up steps and N timed steps (as
// bench_dem's BM_DemStep). One line per thread count on stdout:
//   rockcreep threads=T balls=B bonds=K steps=N wall_s=S psps=P platen_force_N=F bonds_after=K2
// psps: particle-steps per second = B N / S; F: mean of the two platens' forces after the timed steps.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "coupling/case.h"
#include "coupling/packing.h"
#include "dem/checkpoint.h"
#include "dem/engine.h"
#include "dem/genesis.h"

using namespace rockcreep;

namespace {

[[noreturn]] void usage(const std::string &why) {
  std::cerr << "peers_rockcreep: " << why << "\n"
            << "usage: peers_rockcreep CASE.yaml PACKING.csv --out DIR [--steps N] [--warmup W] "
               "[--threads 1,2] [--rate 0.5]\n";
  std::exit(2);
}

std::vector<int> parse_list(const std::string &s) {
  std::vector<int> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stoi(item));
  return v;
}

// Crushes a copy of the specimen on `threads` threads: platens together at `rate` (1/s), `warmup` steps, then
// `steps` timed ones; prints the result line.
void time_crush(const dem::Engine &specimen, int threads, double rate, long steps, long warmup) {
  dem::Engine e = specimen;
  const int bonds = e.bond_count();
  const double height = e.walls().top.z - e.walls().bottom.z;
  e.set_threads(threads);
  e.walls().bottom.velocity = 0.5 * rate * height;
  e.walls().top.velocity = -0.5 * rate * height;
  for (long s = 0; s < warmup; ++s) e.step();
  const auto start = std::chrono::steady_clock::now();
  e.cycle(steps);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double force = 0.5 * (e.walls().bottom.force + e.walls().top.force);
  std::printf(
      "rockcreep threads=%d balls=%zu bonds=%d steps=%ld wall_s=%.4f psps=%.6g platen_force_N=%.6g "
      "bonds_after=%d\n",
      threads, e.balls().size(), bonds, steps, wall, static_cast<double>(e.balls().size()) * steps / wall,
      force, e.bond_count());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char **argv) {
  std::vector<std::string> pos;
  std::filesystem::path out;
  long steps = 2000, warmup = 200;
  double rate = 0.5;
  std::vector<int> threads{1, 2};
  bool reuse = false;
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    auto value = [&]() -> std::string {
      if (a + 1 >= argc) usage(s + " needs a value");
      return argv[++a];
    };
    if (s == "--out")
      out = value();
    else if (s == "--steps")
      steps = std::stol(value());
    else if (s == "--warmup")
      warmup = std::stol(value());
    else if (s == "--threads")
      threads = parse_list(value());
    else if (s == "--rate")
      rate = std::stod(value());
    else if (s == "--reuse")
      reuse = true;
    else if (!s.empty() && s[0] == '-')
      usage("unknown option " + s);
    else
      pos.push_back(s);
  }
  if (pos.size() != 2 || out.empty()) usage("expected CASE.yaml PACKING.csv --out DIR");

  coupling::Case c = coupling::load_case(pos[0]);
  dem::Config cfg = c.dem;
  cfg.specimen.packing = coupling::read_packing(pos[1]);
  cfg.output.snapshot_count = 0;
  cfg.solver.threads = 2;  // genesis is thread-count independent (results identical on any count)
  const dem::Material &m = cfg.material;

  dem::Engine specimen(m, cfg.solver);
  const std::filesystem::path state_file = out / "engine.state";
  if (reuse && std::filesystem::exists(state_file)) {
    std::ifstream f(state_file, std::ios::binary);
    const std::string state((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    dem::restore_engine(specimen, state);
    std::cerr << "peers_rockcreep: specimen restored from " << state_file.string() << "\n";
    for (int t : threads) time_crush(specimen, t, rate, steps, warmup);
    return 0;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const dem::GenesisReport rep = dem::build_specimen(
      specimen, cfg, [](const std::string &line) { std::cerr << "peers_rockcreep: " << line << "\n"; });
  const double genesis_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  specimen.choose_timestep();
  specimen.walls().lateral.active = false;
  const double dt = specimen.timestep();
  std::filesystem::create_directories(out);
  {
    const std::string state = dem::save_engine(specimen);
    std::ofstream f(state_file, std::ios::binary);
    f.write(state.data(), static_cast<std::streamsize>(state.size()));
  }

  // The bonded specimen, for the peers.
  const dem::Balls &b = specimen.balls();
  {
    std::ofstream f(out / "specimen.csv");
    f << "id,x_m,y_m,z_m,radius_m\n";
    char line[256];
    for (std::size_t i = 0; i < b.size(); ++i) {
      std::snprintf(line, sizeof line, "%zu,%.17g,%.17g,%.17g,%.17g\n", i, b.x[i].x, b.x[i].y, b.x[i].z,
                    b.radius[i]);
      f << line;
    }
  }
  const dem::Interactions &in = specimen.interactions();
  int bonds = 0;
  {
    std::ofstream f(out / "bonds.csv");
    f << "i,j,gap_m\n";
    char line[128];
    for (std::size_t k = 0; k < in.size(); ++k) {
      if (!in.bonded[k]) continue;
      const auto i = in.i[k], j = in.j[k];
      const double gap = dem::norm(b.x[j] - b.x[i]) - b.radius[i] - b.radius[j];
      std::snprintf(line, sizeof line, "%d,%d,%.17g\n", i, j, gap);
      f << line;
      ++bonds;
    }
  }
  const dem::Walls &w = specimen.walls();
  const double height = w.top.z - w.bottom.z;
  {
    std::ofstream f(out / "setup.json");
    char buf[4096];
    std::snprintf(
        buf, sizeof buf,
        "{\n"
        "  \"case\": \"%s\",\n  \"packing\": \"%s\",\n"
        "  \"balls\": %zu,\n  \"bonds\": %d,\n  \"genesis_bonds\": %d,\n"
        "  \"timestep_s\": %.17g,\n  \"critical_timestep_s\": %.17g,\n  \"timestep_safety\": %.17g,\n"
        "  \"density_kg_m3\": %.17g,\n  \"density_scale\": %.17g,\n  \"local_damping\": %.17g,\n"
        "  \"contact_modulus_Pa\": %.17g,\n  \"contact_kratio\": %.17g,\n"
        "  \"friction\": %.17g,\n  \"platen_friction\": %.17g,\n"
        "  \"bond_modulus_Pa\": %.17g,\n  \"bond_kratio\": %.17g,\n  \"bond_radius_multiplier\": %.17g,\n"
        "  \"bond_tensile_strength_Pa\": %.17g,\n  \"bond_shear_strength_Pa\": %.17g,\n"
        "  \"bond_friction_angle_rad\": %.17g,\n  \"bond_gap_tolerance_m\": %.17g,\n"
        "  \"radius_min_m\": %.17g,\n  \"specimen_radius_m\": %.17g,\n"
        "  \"platen_bottom_z_m\": %.17g,\n  \"platen_top_z_m\": %.17g,\n"
        "  \"axial_strain_rate\": %.17g,\n  \"platen_speed_m_s\": %.17g,\n"
        "  \"steps\": %ld,\n  \"warmup\": %ld\n}\n",
        pos[0].c_str(), pos[1].c_str(), b.size(), bonds, rep.bonds, dt, specimen.critical_timestep(),
        cfg.solver.timestep_safety, m.density, cfg.solver.density_scale, cfg.solver.local_damping,
        m.contact_modulus, m.contact_kratio, m.friction, m.platen_friction, m.bond_modulus, m.bond_kratio,
        m.bond_radius_multiplier, m.bond_tensile_strength, m.bond_shear_strength, m.bond_friction_angle,
        cfg.genesis.bond_gap_tolerance * m.radius_min * cfg.specimen.resolution_scale, m.radius_min,
        w.lateral.radius, w.bottom.z, w.top.z, rate, 0.5 * rate * height, steps, warmup);
    f << buf;
  }
  std::cerr << "peers_rockcreep: genesis (steps 3-5) took " << genesis_s << " s; " << b.size() << " balls, "
            << bonds << " bonds, dt " << dt << " s; wrote " << out.string() << "\n";

  for (int t : threads) time_crush(specimen, t, rate, steps, warmup);
  return 0;
}
