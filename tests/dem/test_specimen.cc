// Genesis, determinism (seed, threads), servo-confined specimens, configuration errors, a small UCS run.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "dem/checkpoint.h"
#include "dem/genesis.h"
#include "dem/run.h"

using namespace rockcreep::dem;

namespace {
constexpr double kPi = 3.14159265358979323846;

Config small_config(std::uint64_t seed = 7) {
  Config c;
  c.specimen.diameter = 0.02;
  c.specimen.height = 0.04;
  c.specimen.seed = seed;
  c.solver.threads = 1;
  c.output.snapshot_count = 0;
  return c;
}

struct Recorder : Observer {
  std::vector<HistorySample> samples;
  std::vector<Crack> cracks;
  void on_sample(const HistorySample &h) override { samples.push_back(h); }
  void on_crack(const Crack &c) override { cracks.push_back(c); }
};

// What holds each ball after genesis with floater_count = Bonds: its bonds, and the walls within the bond
// gap (walls get no bonds).
std::vector<int> bonds_and_walls_per_ball(const Engine &e, const Config &cfg) {
  const double gap = cfg.genesis.bond_gap_tolerance * cfg.material.radius_min * cfg.specimen.resolution_scale;
  const Balls &b = e.balls();
  const Walls &w = e.walls();
  std::vector<int> c(b.size(), 0);
  const Interactions &in = e.interactions();
  for (std::size_t k = 0; k < in.size(); ++k)
    if (in.bonded[k]) ++c[in.i[k]], ++c[in.j[k]];
  for (std::size_t i = 0; i < b.size(); ++i) {
    const double r = b.radius[i], rho = std::hypot(b.x[i].x, b.x[i].y);
    for (double g : {b.x[i].z - w.bottom.z - r, w.top.z - b.x[i].z - r, w.lateral.radius - rho - r})
      c[i] += g <= gap;
  }
  return c;
}

Stage ucs_stage(double rate = 0.5) {
  Stage s;
  s.kind = StageKind::LoadStrain;
  s.axial_strain_rate = rate;
  return s;
}
}  // namespace

TEST(Genesis, SameSeedSameSpecimenOtherSeedOtherSpecimen) {
  Observer quiet;
  const Packing a = generate_packing(small_config(7), quiet);
  const Packing b = generate_packing(small_config(7), quiet);
  const Packing c = generate_packing(small_config(8), quiet);
  ASSERT_EQ(a.centers.size(), b.centers.size());
  for (std::size_t i = 0; i < a.centers.size(); ++i) {
    ASSERT_EQ(a.centers[i].x, b.centers[i].x);
    ASSERT_EQ(a.centers[i].y, b.centers[i].y);
    ASSERT_EQ(a.centers[i].z, b.centers[i].z);
    ASSERT_EQ(a.radii[i], b.radii[i]);
  }
  bool differs = a.centers.size() != c.centers.size();
  for (std::size_t i = 0; !differs && i < a.centers.size(); ++i) differs = a.centers[i].x != c.centers[i].x;
  EXPECT_TRUE(differs);
}

TEST(Genesis, PackingIsDenseInsideTheVesselAndReportsItself) {
  const Config cfg = small_config();
  Engine e(cfg.material, cfg.solver);
  std::vector<std::string> log;
  const GenesisReport r = build_specimen(e, cfg, [&](const std::string &m) { log.push_back(m); });
  EXPECT_GT(r.balls_placed, 100);
  EXPECT_GT(r.porosity, 0.33);
  EXPECT_LT(r.porosity, 0.5);
  EXPECT_GT(r.coordination, 3.5);       // ball-ball contacts only: the walls hold the outer balls too
  EXPECT_GT(r.bond_coordination, 4.5);  // a connected, bonded solid
  EXPECT_NEAR(r.isotropic_stress, cfg.genesis.isotropic_stress,
              cfg.genesis.isotropic_tolerance * cfg.genesis.isotropic_stress);
  const auto c = bonds_and_walls_per_ball(e, cfg);
  for (int k : c) EXPECT_GE(k, cfg.genesis.min_contacts);  // no floaters left
  for (std::size_t b = 0; b < e.balls().size(); ++b) {
    const auto &x = e.balls().x[b];
    EXPECT_LT(std::hypot(x.x, x.y), 0.5 * cfg.specimen.diameter);
    EXPECT_GT(x.z, 0.0);
    EXPECT_LT(x.z, cfg.specimen.height);
  }
  EXPECT_FALSE(log.empty());
}

TEST(Genesis, FloatersGrowToContactOrAreRemovedAndTheCountsAddUp) {
  struct Variant {
    FloaterTreatment treatment;
    FloaterCount count;
    const char *name;
  };
  int grown_by_bonds = 0, grown_by_contacts = 0;
  for (const Variant v : {Variant{FloaterTreatment::Grow, FloaterCount::Bonds, "grow, bonds"},
                          Variant{FloaterTreatment::Delete, FloaterCount::Bonds, "delete, bonds"},
                          Variant{FloaterTreatment::Grow, FloaterCount::Contacts, "grow, contacts"}}) {
    const FloaterTreatment t = v.treatment;
    Config cfg = small_config();
    cfg.genesis.floaters = t;
    cfg.genesis.floater_count = v.count;
    Engine e(cfg.material, cfg.solver);
    const GenesisReport r = build_specimen(e, cfg, [](const std::string &) {});
    const char *name = v.name;
    (v.count == FloaterCount::Bonds ? grown_by_bonds : grown_by_contacts) +=
        t == FloaterTreatment::Grow ? r.floaters_grown : 0;
    std::printf(
        "%s: %d placed, %d grown (mean radius x %.4f), %d removed; porosity %.4f, interior %.4f; "
        "coordination %.3f, bond coordination %.3f\n",
        name, r.balls_placed, r.floaters_grown, r.floater_growth, r.floaters_removed, r.porosity,
        r.porosity_interior, r.coordination, r.bond_coordination);
    EXPECT_EQ(static_cast<int>(e.balls().size()), r.balls_placed - r.floaters_removed) << name;
    // Every ball is held by min_contacts neighbours or walls: bonds (and walls within the bond gap), or
    // touching contacts with PFC's count.
    const auto held =
        v.count == FloaterCount::Bonds ? bonds_and_walls_per_ball(e, cfg) : e.contacts_per_ball(true);
    for (int k : held) EXPECT_GE(k, cfg.genesis.min_contacts) << name;
    EXPECT_DOUBLE_EQ(r.bond_coordination, 2.0 * r.bonds / static_cast<double>(e.balls().size())) << name;
    EXPECT_EQ(r.bonds, e.bond_count()) << name;
    // Every touching pair is bonded, and so are the pairs within the gap tolerance that do not touch.
    EXPECT_GE(r.bond_coordination, r.coordination) << name;
    // The looser packing against the walls is left out of the interior.
    EXPECT_LT(r.porosity_interior, r.porosity) << name;
    EXPECT_GT(r.porosity_interior, 0.25) << name;
    if (t == FloaterTreatment::Grow) {
      EXPECT_GT(r.floaters_grown, 0);
      EXPECT_GT(r.floater_growth, 1.0);
      EXPECT_LE(r.floater_growth, cfg.genesis.floater_max_growth);
    } else {
      EXPECT_EQ(r.floaters_grown, 0);
      EXPECT_EQ(r.floater_growth, 1.0);
      EXPECT_GT(r.floaters_removed, 0);
    }
  }
  // A contact that is open by less than the bond gap still holds a ball by its bond: counting bonds finds
  // fewer floaters.
  EXPECT_LT(grown_by_bonds, grown_by_contacts);
}

TEST(Genesis, FloatersGrownTheSameOnOneAndTwoThreads) {
  Config c1 = small_config(), c2 = small_config();
  c2.solver.threads = 2;
  Engine e1(c1.material, c1.solver), e2(c2.material, c2.solver);
  const GenesisReport r1 = build_specimen(e1, c1, [](const std::string &) {});
  const GenesisReport r2 = build_specimen(e2, c2, [](const std::string &) {});
  EXPECT_EQ(r1.floaters_grown, r2.floaters_grown);
  EXPECT_EQ(r1.floaters_removed, r2.floaters_removed);
  EXPECT_EQ(r1.floater_growth, r2.floater_growth);
  EXPECT_EQ(r1.porosity_interior, r2.porosity_interior);
  ASSERT_EQ(e1.balls().size(), e2.balls().size());
  for (std::size_t b = 0; b < e1.balls().size(); ++b) {
    ASSERT_EQ(e1.balls().radius[b], e2.balls().radius[b]);
    ASSERT_EQ(e1.balls().x[b].x, e2.balls().x[b].x);
    ASSERT_EQ(e1.balls().x[b].z, e2.balls().x[b].z);
  }
}

TEST(Genesis, SphereVolumeInsideACylinderMatchesKnownCases) {
  const double r = 1e-3, v = 4.0 / 3.0 * kPi * r * r * r;
  // Wholly inside, wholly outside.
  EXPECT_NEAR(sphere_volume_in_cylinder({1e-3, 2e-3, 5e-3}, r, 10e-3, 0.0, 20e-3), v, 1e-12 * v);
  EXPECT_EQ(sphere_volume_in_cylinder({0, 0, 25e-3}, r, 10e-3, 0.0, 20e-3), 0.0);
  EXPECT_EQ(sphere_volume_in_cylinder({12e-3, 0, 5e-3}, r, 10e-3, 0.0, 20e-3), 0.0);
  // Cut in half by an end plane; a cap of height h by the other: pi h^2 (3r - h) / 3.
  EXPECT_NEAR(sphere_volume_in_cylinder({0, 0, 2e-3}, r, 10e-3, 2e-3, 20e-3), 0.5 * v, 1e-12 * v);
  const double h = 0.3e-3;
  EXPECT_NEAR(sphere_volume_in_cylinder({0, 0, 20e-3 - r + h}, r, 10e-3, 0.0, 20e-3),
              v - kPi * h * h * (3 * r - h) / 3.0, 1e-12 * v);
  // Coaxial with a narrower cylinder: the sphere less the ring outside, 4/3 pi (r^2 - a^2)^(3/2) outside.
  const double a = 0.6e-3;
  EXPECT_NEAR(sphere_volume_in_cylinder({0, 0, 5e-3}, r, a, 0.0, 20e-3),
              v - 4.0 / 3.0 * kPi * std::pow(r * r - a * a, 1.5), 1e-9 * v);
  // Centred on the lateral surface of a cylinder much wider than the ball: half, less a curvature term
  // of order r / radius.
  EXPECT_NEAR(sphere_volume_in_cylinder({1.0, 0, 5e-3}, r, 1.0, 0.0, 20e-3), 0.5 * v, 1e-3 * v);
  // Cut by the lateral surface and an end plane at once: against a fixed-seed Monte-Carlo estimate
  // (4e6 points in the cube around the ball: standard error ~ 3e-4 of the ball's volume).
  const Vec3 c{4.6e-3, 0.5e-3, 0.4e-3};
  const double radius = 5e-3, z0 = 0.0, z1 = 20e-3;
  Random rng(11);
  const int n = 4000000;
  int inside = 0;
  for (int k = 0; k < n; ++k) {
    const Vec3 p{c.x + r * (2 * rng.uniform() - 1), c.y + r * (2 * rng.uniform() - 1),
                 c.z + r * (2 * rng.uniform() - 1)};
    if (norm2(p - c) <= r * r && std::hypot(p.x, p.y) <= radius && p.z >= z0 && p.z <= z1) ++inside;
  }
  const double mc = 8 * r * r * r * inside / static_cast<double>(n);
  const double exact = sphere_volume_in_cylinder(c, r, radius, z0, z1);
  EXPECT_NEAR(exact, mc, 2e-3 * v);
  EXPECT_GT(exact, 0.1 * v);
  EXPECT_LT(exact, 0.6 * v);
  // The interior porosity of two balls: one inside, one cut in half by the interior's end.
  Balls b;
  b.x = {{0, 0, 10e-3}, {0, 0, 2e-3}};
  b.radius = {r, r};
  const double R = 6e-3, H = 20e-3, shell = 2e-3;
  const double interior = kPi * (R - shell) * (R - shell) * (H - 2 * shell);
  EXPECT_NEAR(interior_porosity(b, R, H, shell), 1.0 - 1.5 * v / interior, 1e-12);
}

TEST(Determinism, OneAndTwoThreadsGiveIdenticalStates) {
  // One bonded specimen, copied; each copy is crushed fast enough to break bonds, on 1 and on 2 threads.
  const Config cfg = small_config();
  Engine base(cfg.material, cfg.solver);
  build_specimen(base, cfg, [](const std::string &) {});
  base.choose_timestep();
  std::vector<Crack> c1, c2;
  Engine e1 = base, e2 = base;
  e1.set_threads(1);
  e2.set_threads(2);
  e1.on_crack = [&](const Crack &c) { c1.push_back(c); };
  e2.on_crack = [&](const Crack &c) { c2.push_back(c); };
  for (Engine *e : {&e1, &e2}) {
    e->walls().lateral.active = false;
    e->walls().bottom.velocity = 0.1;  // 2 x 0.1 m/s on 40 mm: 5/s
    e->walls().top.velocity = -0.1;
  }
  for (int s = 0; s < 6000; ++s) e1.step(), e2.step();
  ASSERT_GT(c1.size(), 0u);  // the parallel crack path was exercised
  ASSERT_EQ(c1.size(), c2.size());
  for (std::size_t k = 0; k < c1.size(); ++k) {
    ASSERT_EQ(c1[k].ball_i, c2[k].ball_i);
    ASSERT_EQ(c1[k].time, c2[k].time);
  }
  for (std::size_t b = 0; b < e1.balls().size(); ++b) {
    ASSERT_EQ(e1.balls().x[b].x, e2.balls().x[b].x);
    ASSERT_EQ(e1.balls().x[b].z, e2.balls().x[b].z);
    ASSERT_EQ(e1.balls().w[b].y, e2.balls().w[b].y);
  }
  EXPECT_EQ(e1.walls().top.force, e2.walls().top.force);
}

TEST(Determinism, ReorderingForLocalityChangesOnlyTheStorageOrder) {
  // A packing in placement order (random in space), cycled with friction and a moving platen, grown and
  // thinned, three times: as stored on one thread, and reordered for locality on one and two threads. The
  // mean-form unbalanced ratio, the energies and the wall reactions sum over balls and interactions, so
  // they are only the same if those sums keep the logical order.
  Config cfg = small_config();
  cfg.solver.average_ratio = true;
  const Packing packing = compact_packing(cfg, [](const std::string &) {}).packing;
  const double R = 0.5 * cfg.specimen.diameter, H = cfg.specimen.height;
  auto make = [&](int threads) {
    Engine e(cfg.material, cfg.solver);
    e.set_threads(threads);
    e.walls().bottom.z = 0.0, e.walls().top.z = H, e.walls().lateral.radius = R;
    e.platen_area = kPi * R * R;
    for (std::size_t b = 0; b < packing.radii.size(); ++b)
      e.add_ball(packing.centers[b], packing.radii[b], static_cast<std::int32_t>(b));
    e.set_friction(0.5, 0.3, 0.2);
    e.choose_timestep();
    e.walls().top.velocity = -0.05;
    return e;
  };
  Engine plain = make(1), one = make(1), two = make(2);
  one.reorder_for_locality(), two.reorder_for_locality();
  ASSERT_TRUE(one.reordered());
  bool moved = false;  // the storage order is another one
  for (std::size_t b = 0; b < one.balls().size(); ++b)
    moved = moved || one.balls().id[b] != plain.balls().id[b];
  ASSERT_TRUE(moved);
  EXPECT_THROW(save_engine(one), std::logic_error);
  EXPECT_THROW(one.install_bonds(1e-5), std::logic_error);
  std::array<Engine *, 3> engines{&plain, &one, &two};
  auto same_measures = [&] {
    for (Engine *e : {&one, &two}) {
      EXPECT_EQ(e->unbalanced_ratio(), plain.unbalanced_ratio());
      EXPECT_EQ(e->kinetic_energy(), plain.kinetic_energy());
      EXPECT_EQ(e->strain_energy(), plain.strain_energy());
      EXPECT_EQ(e->walls().top.force, plain.walls().top.force);
      EXPECT_EQ(e->walls().lateral.force, plain.walls().lateral.force);
      EXPECT_EQ(e->walls().lateral.stiffness, plain.walls().lateral.stiffness);
      EXPECT_EQ(e->contact_count(), plain.contact_count());
    }
  };
  for (Engine *e : engines) e->scale_radii(1.01), e->cycle(300);
  same_measures();
  EXPECT_GT(plain.walls().top.force, 0.0);
  for (Engine *e : engines) {  // every 17th ball by id goes, one grows
    std::vector<std::uint8_t> remove(e->balls().size(), 0);
    for (std::size_t b = 0; b < remove.size(); ++b) {
      remove[b] = e->balls().id[b] % 17 == 3;
      if (e->balls().id[b] == 40) e->set_radius(b, 1.05 * e->balls().radius[b]);
    }
    e->remove_balls(remove);
    e->cycle(300);
  }
  same_measures();
  one.restore_order(), two.restore_order();
  ASSERT_FALSE(one.reordered());
  for (Engine *e : {&one, &two}) {
    const Balls &a = plain.balls(), &b = e->balls();
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t q = 0; q < a.size(); ++q) {
      ASSERT_EQ(a.id[q], b.id[q]);
      ASSERT_EQ(a.radius[q], b.radius[q]);
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(a.x[q][c], b.x[q][c]);
        ASSERT_EQ(a.v[q][c], b.v[q][c]);
        ASSERT_EQ(a.w[q][c], b.w[q][c]);
        ASSERT_EQ(a.force[q][c], b.force[q][c]);
        ASSERT_EQ(a.torque[q][c], b.torque[q][c]);
      }
    }
    const Interactions &p = plain.interactions(), &r = e->interactions();
    ASSERT_EQ(p.size(), r.size());
    for (std::size_t k = 0; k < p.size(); ++k) {
      ASSERT_EQ(p.i[k], r.i[k]);
      ASSERT_EQ(p.j[k], r.j[k]);
      ASSERT_EQ(p.normal_force[k], r.normal_force[k]);
      for (int c = 0; c < 3; ++c) ASSERT_EQ(p.shear_force[k][c], r.shear_force[k][c]);
    }
  }
}

TEST(Servo, ConfiningWallAndPlatensHoldTheConfiningStress) {
  Config c = small_config();
  Stage s;
  s.kind = StageKind::Confine;
  s.confining_pressure = 5e6;
  c.protocol = {s};
  Recorder r;
  run(c, r);
  ASSERT_FALSE(r.samples.empty());
  const auto &h = r.samples.back();
  EXPECT_NEAR(h.confining_stress, 5e6, 0.01 * 5e6);
  EXPECT_NEAR(h.axial_stress, 5e6, 0.01 * 5e6);
}

TEST(Compression, SmallUniaxialTestPeaksCracksAndSoftens) {
  Config c = small_config();
  c.protocol = {ucs_stage()};
  Recorder r;
  const Result res = run(c, r);
  EXPECT_GT(res.peak_axial_stress, 10e6);
  EXPECT_LT(res.peak_axial_stress, 100e6);
  EXPECT_GT(res.youngs_modulus, 2e9);
  EXPECT_LT(res.youngs_modulus, 30e9);
  EXPECT_GT(res.poisson_ratio, 0.0);
  EXPECT_LT(res.poisson_ratio, 0.5);
  EXPECT_GT(res.cracks_tensile + res.cracks_shear, 10);
  EXPECT_EQ(static_cast<std::size_t>(res.cracks_tensile + res.cracks_shear), r.cracks.size());
  // The run stopped after the post-peak drop.
  EXPECT_LT(r.samples.back().axial_stress, 0.75 * res.peak_axial_stress);
  // Cracks sit inside the specimen and carry unit normals.
  for (const auto &cr : r.cracks) {
    EXPECT_NEAR(norm(cr.normal), 1.0, 1e-12);
    EXPECT_LT(std::hypot(cr.position.x, cr.position.y), 0.5 * c.specimen.diameter + 1e-3);
  }
  // Dilatancy: the lateral strain turns negative (expansion) as the specimen fails.
  EXPECT_LT(r.samples.back().lateral_strain, 0.0);
}

TEST(Config, BadValuesNameTheField) {
  auto expect_error = [](Config c, const std::string &field) {
    try {
      validate(c);
      ADD_FAILURE() << "no error for " << field;
    } catch (const ConfigError &e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  Config c = small_config();
  c.material.radius_min = -1e-3;
  expect_error(c, "material.dem.radius_min");
  c = small_config();
  c.specimen.diameter = 0.005;  // smaller than six balls
  expect_error(c, "specimen.diameter");
  c = small_config();
  c.material.radius_min = 0.03;  // balls larger than the specimen: the message gives 6 x Rmax as what it is
  try {
    validate(c);
    ADD_FAILURE() << "no error for 30 mm balls";
  } catch (const ConfigError &e) {
    const double rmax = 0.03 * c.material.radius_ratio;
    std::ostringstream want;
    want << "6 x " << rmax << " m = " << 6 * rmax << " m";
    EXPECT_NE(std::string(e.what()).find(want.str()), std::string::npos) << e.what();
  }
  // A specimen too large to fill names the dimension, not the resolution, at full resolution.
  c = small_config();
  c.specimen.diameter = 1e300;
  expect_error(c, "specimen.diameter = 1e+300: must be a specimen of at most ~5 million balls");
  c = small_config();
  c.specimen.height = 1e300;
  expect_error(c, "specimen.height = 1e+300");
  c = small_config();
  c.specimen.resolution_scale = 1e-3;
  expect_error(c, "specimen.resolution = 0.001");
  c = small_config();
  c.genesis.target_porosity = 0.1;  // impossible packing
  expect_error(c, "dem.genesis.target_porosity");
  c = small_config();
  c.solver.local_damping = 1.5;
  expect_error(c, "dem.solver.local_damping");
  c = small_config();
  c.specimen.packing = Packing{{{0, 0, 0.01}}, {-1e-3}};
  expect_error(c, "specimen.packing");
  // Packings that are no packing: coincident balls, a ball wider than the specimen, more ball volume than
  // the vessel holds (a lattice whose neighbours overlap by just under half a radius).
  c = small_config();
  c.specimen.packing = Packing{{{0, 0, 0.01}, {1e-3, 0, 0.02}, {0, 0, 0.01}}, {2e-3, 2e-3, 2e-3}};
  expect_error(c, "specimen.packing overlap of balls 0 and 2");
  c = small_config();
  c.specimen.packing = Packing{{{0, 0, 0.02}}, {0.011}};
  expect_error(c, "specimen.packing ball 0 radius");
  c = small_config();
  {
    Packing lattice;
    const double a = 3.05e-3, r = 2e-3;  // overlap 0.95 mm < r/2 = 1 mm; ball volume / a^3 = 1.18
    for (double x = -0.01; x < 0.01; x += a)
      for (double y = -0.01; y < 0.01; y += a)
        for (double z = a / 2; z < 0.04; z += a)
          if (std::hypot(x, y) < 0.01) lattice.centers.push_back({x, y, z}), lattice.radii.push_back(r);
    c.specimen.packing = lattice;
  }
  expect_error(c, "specimen.packing ball volume");
  c = small_config();
  c.material.bond_tensile_strength_sd = 0.6 * c.material.bond_tensile_strength;  // 2 sd below the mean < 0
  expect_error(c, "material.dem.bond_tensile_strength_sd");
  c = small_config();
  c.material.bond_friction_angle = 2.0;  // rad: above 90 degrees
  expect_error(c, "material.dem.bond_friction_angle");
  EXPECT_NO_THROW(validate(small_config()));
}

// A packing of one ball passes validation but makes no specimen (its ball floats and is removed, no bond
// forms): the run stops with that error instead of running on nothing ("time step inf s").
TEST(Genesis, PackingTooSparseForABondIsARuntimeError) {
  Config c = small_config();
  c.specimen.packing = Packing{{{0, 0, 0.02}}, {2e-3}};
  EXPECT_NO_THROW(validate(c));
  Observer quiet;
  try {
    run(c, quiet);
    ADD_FAILURE() << "a one-ball packing ran";
  } catch (const std::runtime_error &e) {
    EXPECT_NE(std::string(e.what()).find("no bonds"), std::string::npos) << e.what();
  }
}

TEST(Genesis, ImportedPackingIsUsedAsGiven) {
  Observer quiet;
  const Packing p = generate_packing(small_config(3), quiet);
  Config c = small_config(99);  // the seed no longer matters
  c.specimen.packing = p;
  Engine e(c.material, c.solver);
  const GenesisReport r = build_specimen(e, c, [](const std::string &) {});
  EXPECT_EQ(r.balls_placed, static_cast<int>(p.centers.size()));
  EXPECT_GT(r.bonds, r.balls_placed);
}

TEST(Protocol, AHoldWithItsOwnStressRampsToItFirst) {
  // The protocol layer's meaning of a hold (protocol/plan.h), as the FEM runs it: a hold given a stress
  // holds that stress, not the one the stage before left. The DEM gets there by a quasi-static servo ramp.
  Config c = small_config();
  Stage ramp;
  ramp.kind = StageKind::LoadStress;
  ramp.target_axial_stress = 6e6;
  Stage hold;
  hold.kind = StageKind::Hold;
  hold.target_axial_stress = 10e6;
  hold.duration = 100;
  Stage keep = hold;
  keep.target_axial_stress = 0;  // keeps the stress the hold before it held
  c.protocol = {ramp, hold, keep};
  Recorder r;
  const Result res = run(c, r);
  // Below the strength: the holds run their course, or their creep dies out (stable).
  EXPECT_TRUE(res.status == RunStatus::Completed || res.status == RunStatus::Stable) << to_string(res.status);
  double end_ramp = 0, end_hold = 0, end_keep = 0;
  for (const auto &h : r.samples) {
    if (h.stage == 0) end_ramp = h.axial_stress;
    if (h.stage == 1) end_hold = h.axial_stress;
    if (h.stage == 2) end_keep = h.axial_stress;
  }
  EXPECT_NEAR(end_ramp, 6e6, 0.02 * 6e6);
  EXPECT_NEAR(end_hold, 10e6, 0.02 * 10e6);
  EXPECT_NEAR(end_keep, 10e6, 0.02 * 10e6);
}

TEST(Creep, HoldAtHighStressCreepsAndCracksInCreepTime) {
  // Ramp a small specimen to ~80% of its strength (about 20 MPa, see the compression test) and hold:
  // strain grows with creep time and bonds break by corrosion, stamped with their creep time.
  double tf[3] = {-1, -1, -1};
  int which = 0;
  for (const char *scheme : {"reference", "fast", "rapid"}) {
    Config c = small_config();
    c.solver.creep_scheme = scheme;
    Stage ramp;
    ramp.kind = StageKind::LoadStress;
    ramp.target_axial_stress = 16e6;
    ramp.axial_strain_rate = 0.5;
    Stage hold;
    hold.kind = StageKind::Hold;
    hold.duration = 1e12;
    hold.until_failure = true;
    c.protocol = {ramp, hold};
    Recorder r;
    const Result res = run(c, r);
    std::vector<HistorySample> in_hold;
    for (const auto &h : r.samples)
      if (h.stage == 1) in_hold.push_back(h);
    ASSERT_GT(in_hold.size(), 3u) << scheme;
    for (std::size_t i = 1; i < in_hold.size(); ++i)
      EXPECT_GE(in_hold[i].creep_time, in_hold[i - 1].creep_time);
    EXPECT_GT(in_hold.back().axial_strain, in_hold.front().axial_strain) << scheme;
    EXPECT_GT(res.creep_steps, 2) << scheme;
    int creep_cracks = 0;
    for (const auto &cr : r.cracks) creep_cracks += cr.creep_time > 0.0;
    std::printf("%s: %s, t_f %.4g s, %lld creep steps, %d cracks in creep\n", scheme, to_string(res.status),
                res.time_to_failure, static_cast<long long>(res.creep_steps), creep_cracks);
    EXPECT_TRUE(res.status == RunStatus::Failed || res.status == RunStatus::Stable) << scheme;
    if (res.status == RunStatus::Failed) {
      EXPECT_GT(creep_cracks, 0) << scheme;
      EXPECT_GT(res.time_to_failure, 0.0) << scheme;
    }
    if (res.status == RunStatus::Failed) {
      // The hold's cracks by mode, before and during the collapse, add up to the hold's records.
      std::int64_t tensile = 0, shear = 0;
      for (const auto &cr : r.cracks)
        if (cr.stage == 1) ++(cr.mode == CrackMode::Tensile ? tensile : shear);
      EXPECT_EQ(res.creep_cracks_tensile_before_collapse + res.collapse_cracks_tensile, tensile) << scheme;
      EXPECT_EQ(res.creep_cracks_shear_before_collapse + res.collapse_cracks_shear, shear) << scheme;
      EXPECT_EQ(res.creep_cracks_before_collapse,
                res.creep_cracks_tensile_before_collapse + res.creep_cracks_shear_before_collapse)
          << scheme;
      EXPECT_GT(res.collapse_cracks_tensile + res.collapse_cracks_shear, 0) << scheme;
      // Cracks before the collapse are older than t_f; the collapse's are at t_f (creep time stands still).
      const double t_end = r.samples.back().creep_time;
      int at_end = 0;
      for (const auto &cr : r.cracks) at_end += cr.stage == 1 && cr.creep_time == t_end;
      EXPECT_GE(at_end, res.collapse_cracks_tensile + res.collapse_cracks_shear) << scheme;
      std::printf("%s: hold cracks %lld tensile + %lld shear before the collapse, %lld + %lld in it\n",
                  scheme, static_cast<long long>(res.creep_cracks_tensile_before_collapse),
                  static_cast<long long>(res.creep_cracks_shear_before_collapse),
                  static_cast<long long>(res.collapse_cracks_tensile),
                  static_cast<long long>(res.collapse_cracks_shear));
    }
    tf[which++] = res.time_to_failure;
    EXPECT_NEAR(in_hold.front().axial_stress, 16e6, 0.02 * 16e6) << scheme;
  }
  // The schemes integrate the same law: same outcome, times to failure within 10%.
  EXPECT_NEAR(tf[1], tf[0], 0.1 * std::fabs(tf[0])) << "fast";
  EXPECT_NEAR(tf[2], tf[0], 0.1 * std::fabs(tf[0])) << "rapid";
}
