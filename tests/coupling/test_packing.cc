// Packings: CSV and HDF5 round trips; every bad packing names the file and the row.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <limits>

#include "coupling/hdf5_table.h"
#include "coupling/packing.h"
#include "test_util.h"

namespace rockcreep::coupling {
namespace {

using testing::ScratchDir;
using testing::write_text;

dem::Packing sample_packing() {
  dem::Packing p;
  for (int i = 0; i < 50; ++i) {
    p.centers.push_back({0.001 * i, -0.0005 * i, 0.1 / 3.0 + i * 1e-4});
    p.radii.push_back(0.002 + 1e-5 * i);
  }
  return p;
}

void expect_same(const dem::Packing &a, const dem::Packing &b) {
  ASSERT_EQ(a.radii.size(), b.radii.size());
  for (std::size_t i = 0; i < a.radii.size(); ++i) {
    EXPECT_EQ(a.centers[i].x, b.centers[i].x);
    EXPECT_EQ(a.centers[i].y, b.centers[i].y);
    EXPECT_EQ(a.centers[i].z, b.centers[i].z);
    EXPECT_EQ(a.radii[i], b.radii[i]);
  }
}

PackingError packing_error(const std::filesystem::path &p) {
  try {
    read_packing(p);
  } catch (const PackingError &e) {
    return e;
  }
  ADD_FAILURE() << "no PackingError for " << p;
  return PackingError("", -1, "");
}

TEST(coupling_Packing, CsvRoundTripIsExact) {
  ScratchDir dir;
  const dem::Packing p = sample_packing();
  write_packing(dir / "p.csv", p);
  EXPECT_EQ(testing::read_text(dir / "p.csv").rfind("x_m,y_m,z_m,radius_m\n", 0), 0u);
  EXPECT_FALSE(std::filesystem::exists(dir / "p.csv.part"));
  expect_same(p, read_packing(dir / "p.csv"));
}

TEST(coupling_Packing, Hdf5RoundTripIsExact) {
  ScratchDir dir;
  const dem::Packing p = sample_packing();
  write_packing(dir / "p.h5", p);
  expect_same(p, read_packing(dir / "p.h5"));
  H5Id f = open_h5_file(dir / "p.h5");
  std::vector<hsize_t> dims;
  read_dataset(f, "centers", dims);
  EXPECT_EQ(dims, (std::vector<hsize_t>{50, 3}));
  read_dataset(f, "radii", dims);
  EXPECT_EQ(dims, (std::vector<hsize_t>{50}));
}

TEST(coupling_Packing, CsvAcceptsCommentsBlankLinesAndSpaces) {
  ScratchDir dir;
  write_text(dir / "p.csv", "# exported\nx_m, y_m, z_m, radius_m\r\n\n 0.01 , 0 , 0.02 , 0.002 \r\n");
  const dem::Packing p = read_packing(dir / "p.csv");
  ASSERT_EQ(p.radii.size(), 1u);
  EXPECT_DOUBLE_EQ(p.centers[0].x, 0.01);
}

TEST(coupling_Packing, CsvNegativeRadiusNamesFileAndLine) {
  ScratchDir dir;
  write_text(dir / "p.csv", "x_m,y_m,z_m,radius_m\n0,0,0,0.002\n0,0,0,0.002\n0,0,0,-0.002\n");
  const PackingError e = packing_error(dir / "p.csv");
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(std::string(e.what()), (dir / "p.csv").string() + ":4: radius_m must be > 0, got -0.002");
}

TEST(coupling_Packing, CsvNanIsAnError) {
  ScratchDir dir;
  write_text(dir / "p.csv", "x_m,y_m,z_m,radius_m\n0,nan,0,0.002\n");
  const PackingError e = packing_error(dir / "p.csv");
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(e.message().find("y_m is not finite"), std::string::npos) << e.what();
}

TEST(coupling_Packing, CsvWrongColumnsAreErrors) {
  ScratchDir dir;
  write_text(dir / "a.csv", "x,y,z,r\n0,0,0,0.002\n");
  EXPECT_EQ(packing_error(dir / "a.csv").line(), 1);
  write_text(dir / "b.csv", "x_m,y_m,z_m,radius_m\n0,0,0.002\n");
  const PackingError b = packing_error(dir / "b.csv");
  EXPECT_EQ(b.line(), 2);
  EXPECT_NE(b.message().find("expected 4 columns"), std::string::npos);
  write_text(dir / "c.csv", "x_m,y_m,z_m,radius_m\n0,0,0,0.002,\n");
  EXPECT_NE(packing_error(dir / "c.csv").message().find("got 5"), std::string::npos);
  write_text(dir / "d.csv", "x_m,y_m,z_m,radius_m\n0,zero,0,0.002\n");
  EXPECT_NE(packing_error(dir / "d.csv").message().find("y_m: 'zero' is not a number"), std::string::npos);
}

TEST(coupling_Packing, EmptyOrMissingFilesAreErrors) {
  ScratchDir dir;
  write_text(dir / "empty.csv", "");
  EXPECT_NE(packing_error(dir / "empty.csv").message().find("empty file"), std::string::npos);
  write_text(dir / "header.csv", "x_m,y_m,z_m,radius_m\n");
  EXPECT_NE(packing_error(dir / "header.csv").message().find("no balls"), std::string::npos);
  EXPECT_NE(packing_error(dir / "missing.csv").message().find("cannot open"), std::string::npos);
  EXPECT_NE(packing_error(dir / "missing.h5").message().find("no such file"), std::string::npos);
  write_text(dir / "p.txt", "x");
  EXPECT_NE(packing_error(dir / "p.txt").message().find("use .csv, .h5 or .hdf5"), std::string::npos);
  write_text(dir / "fake.h5", "not hdf5");
  EXPECT_NE(packing_error(dir / "fake.h5").message().find("not an HDF5 file"), std::string::npos);
}

TEST(coupling_Packing, Hdf5ShapeErrors) {
  ScratchDir dir;
  const std::vector<double> c6 = {0, 0, 0, 0, 0, 0}, r2 = {0.002, 0.002}, r3 = {0.002, 0.002, 0.002};
  {
    H5Id f = create_h5_file(dir / "no_radii.h5");
    write_dataset(f, "centers", {2, 3}, c6.data());
  }
  EXPECT_NE(packing_error(dir / "no_radii.h5").message().find("no dataset 'radii'"), std::string::npos);
  {
    H5Id f = create_h5_file(dir / "shape.h5");
    write_dataset(f, "centers", {3, 2}, c6.data());
    write_dataset(f, "radii", {3}, r3.data());
  }
  EXPECT_NE(packing_error(dir / "shape.h5").message().find("N x 3"), std::string::npos);
  {
    H5Id f = create_h5_file(dir / "count.h5");
    write_dataset(f, "centers", {2, 3}, c6.data());
    write_dataset(f, "radii", {3}, r3.data());
  }
  EXPECT_NE(packing_error(dir / "count.h5").message().find("2 rows but 'radii' has 3"), std::string::npos);
}

TEST(coupling_Packing, Hdf5BadValueNamesTheRow) {
  ScratchDir dir;
  const std::vector<double> c = {0, 0, 0, 0, 0, std::numeric_limits<double>::quiet_NaN()}, r = {0.002, 0.002};
  {
    H5Id f = create_h5_file(dir / "nan.h5");
    write_dataset(f, "centers", {2, 3}, c.data());
    write_dataset(f, "radii", {2}, r.data());
  }
  const PackingError e = packing_error(dir / "nan.h5");
  EXPECT_EQ(e.line(), 1);
  EXPECT_EQ(std::string(e.what()), (dir / "nan.h5").string() + ": row 1: z_m is not finite (nan)");
}

TEST(coupling_Packing, FifoIsNoPacking) {
  // A FIFO named as the packing used to block `check` for ever (the material file's was refused already).
  ScratchDir dir;
  for (const char *name : {"p.csv", "p.h5"}) {
    ASSERT_EQ(::mkfifo((dir / name).c_str(), 0600), 0);
    EXPECT_NE(packing_error(dir / name).message().find("not a regular file"), std::string::npos) << name;
  }
  EXPECT_NE(packing_error(dir.path()).message().find("not a regular file"), std::string::npos);
}

TEST(coupling_Packing, PackingThatCannotBecomeASpecimenIsRefused) {
  // A packing of one ball, or of balls too sparse to touch, passed `check` and ran (a time step of inf s,
  // strains of nan, or every ball removed as a floater). Refused with the packing file's name.
  dem::Specimen s;  // 50 x 100 mm
  const auto message = [&](const dem::Packing &p) -> std::string {
    try {
      check_packing_fills(p, s, "pack.csv");
    } catch (const PackingError &e) {
      EXPECT_EQ(e.file(), "pack.csv");
      return e.what();
    }
    return "";
  };
  dem::Packing one;
  one.centers = {{0, 0, 0.05}};
  one.radii = {0.02};
  EXPECT_NE(message(one).find("pack.csv: a packing of 1 ball is no specimen"), std::string::npos)
      << message(one);
  // 50 balls of about 2 mm in the 196 cm^3 specimen: they fill about 1% of it.
  EXPECT_NE(
      message(sample_packing()).find("50 balls fill 1.22% of the 50 x 100 mm specimen (porosity 0.9878)"),
      std::string::npos)
      << message(sample_packing());
  EXPECT_NE(message(sample_packing()).find("porosity below 0.8"), std::string::npos);
  // Balls on a cubic lattice of their diameter fill pi/6 = 52% of the space: accepted (the porosity genesis
  // reaches is about 0.4).
  dem::Packing lattice;
  const double r = 0.0025;
  for (double x = -0.025 + r; x < 0.025 - r; x += 2 * r)
    for (double y = -0.025 + r; y < 0.025 - r; y += 2 * r)
      for (double z = r; z < 0.1 - r; z += 2 * r)
        if (std::hypot(x, y) < 0.025 - r) lattice.centers.push_back({x, y, z}), lattice.radii.push_back(r);
  EXPECT_EQ(message(lattice), "");
  // Through `check`, which names the packing file: exit status 2.
  ScratchDir dir;
  write_text(dir / "one.csv", "x_m,y_m,z_m,radius_m\n0,0,0.02,0.002\n");
  write_text(dir / "one.yaml", testing::minimal_case("", "packing: one.csv"));
  const auto r1 = testing::run_command(testing::quoted(testing::rockcreep_exe()) + " check " +
                                       testing::quoted(dir / "one.yaml"));
  EXPECT_EQ(r1.status, 2) << r1.output;
  EXPECT_NE(r1.output.find((dir / "one.csv").string() + ": a packing of 1 ball"), std::string::npos)
      << r1.output;
}

}  // namespace
}  // namespace rockcreep::coupling
