// The writers: JSON, streaming HDF5 tables (read back with the HDF5 library and with h5py), atomic
// files, XDMF snapshots whose every reference resolves in the HDF5 file.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coupling/hdf5_table.h"
#include "coupling/json.h"
#include "coupling/snapshots.h"
#include "io/atomic_file.h"
#include "test_util.h"

namespace rockcreep::coupling {
namespace {

using testing::quoted;
using testing::run_command;
using testing::ScratchDir;
using testing::system_python;

// ---- JSON ------------------------------------------------------------------------------------------------

TEST(coupling_Json, WritesNestedDocument) {
  JsonWriter j;
  j.begin_object();
  j.field("name", "a \"quoted\"\\ name\n\x01");
  j.field("n", 3).field("x", 0.25).field("big", 1e300).field("ok", true);
  j.field("nan", std::numeric_limits<double>::quiet_NaN());
  j.key("list").begin_array().value(1).value("two").null().begin_object().end_object().end_array();
  j.key("empty").begin_array().end_array();
  j.end_object();
  const std::string s = j.str();
  EXPECT_NE(s.find("\"a \\\"quoted\\\"\\\\ name\\n\\u0001\""), std::string::npos) << s;
  EXPECT_NE(s.find("\"nan\": null"), std::string::npos) << s;
  EXPECT_NE(s.find("\"empty\": []"), std::string::npos) << s;
}

TEST(coupling_Json, PythonParsesIt) {
  ScratchDir dir;
  JsonWriter j;
  j.begin_object().field("ucs_pa", 47.27e6).field("s", "tab\there").field("tiny", 8e-15);
  j.key("a").begin_array().value(-1).value(false).end_array().end_object();
  io::write_file_atomically(dir / "x.json", j.str());
  const auto r =
      run_command(std::string(system_python()) + " -c \"import json,sys; d=json.load(open(sys.argv[1])); " +
                  "assert d['ucs_pa']==47.27e6 and d['s']=='tab\\there' and d['tiny']==8e-15 and " +
                  "d['a']==[-1, False], d; print('ok')\" " + quoted(dir / "x.json"));
  EXPECT_EQ(r.status, 0) << r.output;
}

TEST(coupling_Json, MisuseIsALogicError) {
  JsonWriter j;
  j.begin_object();
  EXPECT_THROW(j.value(1), std::logic_error);
  EXPECT_THROW(j.str(), std::logic_error);
  JsonWriter a;
  a.begin_array();
  EXPECT_THROW(a.key("k"), std::logic_error);
  EXPECT_THROW(a.end_object(), std::logic_error);
}

// ---- Atomic files
// ------------------------------------------------------------------------------------------

TEST(coupling_AtomicFile, WritesThenRenames) {
  ScratchDir dir;
  io::write_file_atomically(dir / "a.txt", "hello");
  EXPECT_EQ(testing::read_text(dir / "a.txt"), "hello");
  EXPECT_FALSE(std::filesystem::exists(dir / "a.txt.part"));
  io::write_file_atomically(dir / "a.txt", "again");
  EXPECT_EQ(testing::read_text(dir / "a.txt"), "again");
  EXPECT_THROW(io::write_file_atomically(dir / "no/such/dir/a.txt", "x"), std::runtime_error);
}

// ---- HDF5 tables
// -------------------------------------------------------------------------------------------

std::vector<Column> two_columns() {
  return {{"time", "s", ColumnType::Double}, {"stress", "Pa", ColumnType::Double}};
}

TEST(coupling_Hdf5Table, StreamsRowsAcrossChunksAndReadsBack) {
  ScratchDir dir;
  {
    Hdf5StreamFile f(dir / "h.h5");
    Hdf5TableWriter &t = f.add_table("dem", two_columns());
    for (int i = 0; i < 1500; ++i) t.append({0.5 * i, 1e6 * i});  // 1500 > the 512-row chunk
    EXPECT_EQ(t.rows(), 1500u);
    f.commit();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "h.h5.part"));
  const Hdf5Table t = read_hdf5_table(dir / "h.h5", "dem");
  EXPECT_EQ(t.columns, (std::vector<std::string>{"time", "stress"}));
  EXPECT_EQ(t.units.at("time"), "s");
  EXPECT_EQ(t.units.at("stress"), "Pa");
  ASSERT_EQ(t.data.at("time").size(), 1500u);
  EXPECT_EQ(t.data.at("time")[1499], 0.5 * 1499);
  EXPECT_EQ(t.data.at("stress")[700], 700e6);
}

TEST(coupling_Hdf5Table, RowOfWrongLengthIsAnError) {
  ScratchDir dir;
  Hdf5StreamFile f(dir / "h.h5");
  Hdf5TableWriter &t = f.add_table("g", two_columns());
  EXPECT_THROW(t.append({1.0}), Hdf5Error);
}

TEST(coupling_Hdf5Table, IncompleteFileKeepsItsPartName) {
  ScratchDir dir;
  {
    Hdf5StreamFile f(dir / "h.h5");
    f.add_table("dem", two_columns()).append({1, 2});
    f.flush();
    EXPECT_TRUE(std::filesystem::exists(dir / "h.h5.part"));
    EXPECT_FALSE(std::filesystem::exists(dir / "h.h5"));
  }  // destroyed without commit(): a failed run
  EXPECT_TRUE(std::filesystem::exists(dir / "h.h5.part"));
  EXPECT_FALSE(std::filesystem::exists(dir / "h.h5"));
  EXPECT_EQ(read_hdf5_table(dir / "h.h5.part", "dem").data.at("stress"), std::vector<double>{2});
}

TEST(coupling_Hdf5Table, Int64ColumnsAndH5pyReadback) {
  ScratchDir dir;
  {
    Hdf5StreamFile f(dir / "c.h5");
    Hdf5TableWriter &t =
        f.add_table("cracks", {{"x", "m", ColumnType::Double}, {"mode", "1", ColumnType::Int64}});
    t.append({0.25, 1});
    t.append({-0.5, 0});
    f.commit();
  }
  const std::string script =
      "import h5py,sys\n"
      "f=h5py.File(sys.argv[1],'r'); g=f['cracks']\n"
      "cols=[c.decode() if isinstance(c,bytes) else c for c in g.attrs['columns']]\n"
      "assert cols==['x','mode'], cols\n"
      "u=g['x'].attrs['units']; u=u.decode() if isinstance(u,bytes) else u\n"
      "assert u=='m', u\n"
      "assert list(g['x'][:])==[0.25,-0.5]\n"
      "assert g['mode'].dtype.kind=='i' and list(g['mode'][:])==[1,0]\n"
      "print('ok')\n";
  testing::write_text(dir / "check.py", script);
  const auto r =
      run_command(std::string(system_python()) + " " + quoted(dir / "check.py") + " " + quoted(dir / "c.h5"));
  EXPECT_EQ(r.status, 0) << r.output;
}

// ---- Snapshots (XDMF + HDF5) ------------------------------------------------------------------------------

dem::Snapshot sample_snapshot(double time, int cracks) {
  dem::Snapshot s;
  s.time = time;
  s.stage = 0;
  for (int i = 0; i < 4; ++i) {
    s.centers.push_back({0.001 * i, 0, 0.002 * i});
    s.velocities.push_back({0, 0, -0.01 * i});
    s.radii.push_back(0.002);
  }
  s.bonds = {{0, 1}, {1, 2}, {2, 3}};
  s.bond_radii = {0.002, 0.0019, 0.0018};
  for (int k = 0; k < cracks; ++k) {
    dem::Crack c;
    c.time = time;
    c.position = {0.0005, 0, 0.001 * k};
    c.normal = {1, 0, 0};
    c.mode = k % 2 ? dem::CrackMode::Shear : dem::CrackMode::Tensile;
    s.cracks.push_back(c);
  }
  return s;
}

// Parses the .xmf with Python's XML parser and checks that every HDF reference exists in the .h5 with
// the dimensions the XDMF states.
const char *const kCheckXdmf =
    "import sys, os, h5py, xml.etree.ElementTree as ET\n"
    "xmf=sys.argv[1]; root=ET.parse(xmf).getroot()\n"
    "temporal=root.find('Domain/Grid'); assert temporal.get('CollectionType')=='Temporal'\n"
    "steps=temporal.findall('Grid'); print('steps', len(steps))\n"
    "times=[float(g.find('Time').get('Value')) for g in steps]\n"
    "assert times==sorted(times), times\n"
    "n=0\n"
    "for item in root.iter('DataItem'):\n"
    "    fname, path = item.text.strip().split(':')\n"
    "    with h5py.File(os.path.join(os.path.dirname(xmf), fname), 'r') as f:\n"
    "        dims=tuple(int(d) for d in item.get('Dimensions').split())\n"
    "        assert f[path].shape==dims, (path, f[path].shape, dims)\n"
    "    n+=1\n"
    "for g in temporal.iter('Grid'):\n"
    "    t=g.find('Topology')\n"
    "    if t is not None: assert t.get('TopologyType') in ('Polyvertex','Polyline')\n"
    "print('items', n)\n";

TEST(coupling_Snapshots, XdmfReferencesResolveInTheHdf5File) {
  ScratchDir dir;
  {
    SnapshotWriter w(dir / "snapshots.h5");
    w.write(sample_snapshot(0.0, 0));
    w.write(sample_snapshot(0.5, 3));
    EXPECT_EQ(w.count(), 2u);
    EXPECT_FALSE(std::filesystem::exists(dir / "snapshots.xmf"));
    w.commit(dir / "snapshots.xmf");
  }
  const std::string xmf = testing::read_text(dir / "snapshots.xmf");
  EXPECT_NE(xmf.find("CollectionType=\"Temporal\""), std::string::npos);
  EXPECT_NE(xmf.find("TopologyType=\"Polyline\" NumberOfElements=\"3\" NodesPerElement=\"2\""),
            std::string::npos);
  EXPECT_NE(xmf.find("Name=\"radius\""), std::string::npos);
  EXPECT_NE(xmf.find("Name=\"velocity\" AttributeType=\"Vector\""), std::string::npos);
  EXPECT_NE(xmf.find("Name=\"normal\""), std::string::npos);
  // The first snapshot has no cracks: no empty crack grid.
  EXPECT_EQ(xmf.find("Name=\"cracks\""), xmf.rfind("Name=\"cracks\""));
  testing::write_text(dir / "check.py", kCheckXdmf);
  const auto r = run_command(std::string(system_python()) + " " + quoted(dir / "check.py") + " " +
                             quoted(dir / "snapshots.xmf"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("steps 2"), std::string::npos) << r.output;
}

TEST(coupling_Snapshots, InconsistentSnapshotIsAnError) {
  ScratchDir dir;
  SnapshotWriter w(dir / "s.h5");
  dem::Snapshot s = sample_snapshot(0, 0);
  s.bonds.push_back({0, 9});
  s.bond_radii.push_back(0.001);
  EXPECT_THROW(w.write(s), Hdf5Error);
  s = sample_snapshot(0, 0);
  s.radii.pop_back();
  EXPECT_THROW(w.write(s), Hdf5Error);
}

}  // namespace
}  // namespace rockcreep::coupling
