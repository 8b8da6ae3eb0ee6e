#include "coupling/snapshots.h"

#include <cstdio>
#include <numeric>
#include <sstream>

#include "coupling/units.h"
#include "io/atomic_file.h"

namespace rockcreep::coupling {

namespace {

std::vector<double> flatten(const std::vector<dem::Vec3> &v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const dem::Vec3 &p : v) out.insert(out.end(), {p.x, p.y, p.z});
  return out;
}

std::string item(const std::string &h5, const std::string &path, std::size_t rows, int cols, bool integer) {
  std::ostringstream s;
  s << "<DataItem Dimensions=\"" << rows;
  if (cols > 1) s << " " << cols;
  s << "\" NumberType=\"" << (integer ? "Int" : "Float") << "\" Precision=\"8\" Format=\"HDF\">" << h5 << ":"
    << path << "</DataItem>";
  return s.str();
}

}  // namespace

SnapshotWriter::SnapshotWriter(std::filesystem::path h5_path) : file_(std::move(h5_path)) {}

void SnapshotWriter::write(const dem::Snapshot &s) {
  const std::size_t n = s.centers.size();
  if (s.radii.size() != n || (!s.velocities.empty() && s.velocities.size() != n)) {
    throw Hdf5Error("snapshot: centers, radii and velocities differ in length");
  }
  if (s.bond_radii.size() != s.bonds.size())
    throw Hdf5Error("snapshot: bonds and bond_radii differ in length");
  for (const auto &b : s.bonds) {
    for (int k = 0; k < 2; ++k) {
      if (b[k] < 0 || static_cast<std::size_t>(b[k]) >= n)
        throw Hdf5Error("snapshot: bond refers to a missing ball");
    }
  }
  char name[32];
  std::snprintf(name, sizeof name, "snapshot_%06zu", entries_.size());
  H5Id g = create_group(file_.id(), name);
  write_string_attribute(g, "time_units", "s");
  {
    H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
    H5Id a(H5Acreate2(g, "time", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    H5Awrite(a, H5T_NATIVE_DOUBLE, &s.time);
  }

  const hsize_t hn = n;
  write_dataset(g, "ball_centers", {hn, 3}, flatten(s.centers).data());
  write_dataset(g, "ball_radius", {hn}, s.radii.data());
  std::vector<dem::Vec3> velocities = s.velocities;
  velocities.resize(n);
  write_dataset(g, "ball_velocity", {hn, 3}, flatten(velocities).data());
  std::vector<std::int64_t> ids(n);
  std::iota(ids.begin(), ids.end(), 0);
  write_dataset(g, "ball_ids", {hn}, ids.data());

  std::vector<std::int64_t> bonds;
  for (const auto &b : s.bonds) {
    bonds.push_back(b[0]);
    bonds.push_back(b[1]);
  }
  const hsize_t hm = s.bonds.size();
  write_dataset(g, "bonds", {hm, 2}, bonds.data());
  write_dataset(g, "bond_radius", {hm}, s.bond_radii.data());

  const hsize_t hc = s.cracks.size();
  std::vector<dem::Vec3> positions, normals;
  std::vector<double> mode, time;
  for (const dem::Crack &c : s.cracks) {
    positions.push_back(c.position);
    normals.push_back(c.normal);
    mode.push_back(static_cast<int>(c.mode));
    time.push_back(c.time);
  }
  std::vector<std::int64_t> crack_ids(s.cracks.size());
  std::iota(crack_ids.begin(), crack_ids.end(), 0);
  write_dataset(g, "crack_positions", {hc, 3}, flatten(positions).data());
  write_dataset(g, "crack_normals", {hc, 3}, flatten(normals).data());
  write_dataset(g, "crack_mode", {hc}, mode.data());
  write_dataset(g, "crack_time", {hc}, time.data());
  write_dataset(g, "crack_ids", {hc}, crack_ids.data());

  entries_.push_back({name, s.time, s.stage, n, s.bonds.size(), s.cracks.size()});
  file_.flush();
}

void SnapshotWriter::commit(const std::filesystem::path &xmf_path) {
  const std::string h5_name = file_.path().filename().string();
  file_.commit();
  io::write_file_atomically(xmf_path, xdmf(h5_name, entries_));
}

std::string SnapshotWriter::xdmf(const std::string &h5, const std::vector<Entry> &entries) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n"
    << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
    << " <Domain>\n"
    << "  <Grid Name=\"dem\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const Entry &e : entries) {
    const std::string g = "/" + e.group + "/";
    x << "   <Grid Name=\"" << e.group << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
      << "    <Time Value=\"" << format_number(e.time) << "\"/>\n";
    if (e.balls > 0) {
      x << "    <Grid Name=\"balls\" GridType=\"Uniform\">\n"
        << "     <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << e.balls
        << "\" NodesPerElement=\"1\">\n"
        << "      " << item(h5, g + "ball_ids", e.balls, 1, true) << "\n"
        << "     </Topology>\n"
        << "     <Geometry GeometryType=\"XYZ\">\n"
        << "      " << item(h5, g + "ball_centers", e.balls, 3, false) << "\n"
        << "     </Geometry>\n"
        << "     <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << "      " << item(h5, g + "ball_radius", e.balls, 1, false) << "\n"
        << "     </Attribute>\n"
        << "     <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
        << "      " << item(h5, g + "ball_velocity", e.balls, 3, false) << "\n"
        << "     </Attribute>\n"
        << "    </Grid>\n";
    }
    if (e.bonds > 0) {
      x << "    <Grid Name=\"bonds\" GridType=\"Uniform\">\n"
        << "     <Topology TopologyType=\"Polyline\" NumberOfElements=\"" << e.bonds
        << "\" NodesPerElement=\"2\">\n"
        << "      " << item(h5, g + "bonds", e.bonds, 2, true) << "\n"
        << "     </Topology>\n"
        << "     <Geometry GeometryType=\"XYZ\">\n"
        << "      " << item(h5, g + "ball_centers", e.balls, 3, false) << "\n"
        << "     </Geometry>\n"
        << "     <Attribute Name=\"bond_radius\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << "      " << item(h5, g + "bond_radius", e.bonds, 1, false) << "\n"
        << "     </Attribute>\n"
        << "    </Grid>\n";
    }
    if (e.cracks > 0) {
      x << "    <Grid Name=\"cracks\" GridType=\"Uniform\">\n"
        << "     <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << e.cracks
        << "\" NodesPerElement=\"1\">\n"
        << "      " << item(h5, g + "crack_ids", e.cracks, 1, true) << "\n"
        << "     </Topology>\n"
        << "     <Geometry GeometryType=\"XYZ\">\n"
        << "      " << item(h5, g + "crack_positions", e.cracks, 3, false) << "\n"
        << "     </Geometry>\n"
        << "     <Attribute Name=\"normal\" AttributeType=\"Vector\" Center=\"Node\">\n"
        << "      " << item(h5, g + "crack_normals", e.cracks, 3, false) << "\n"
        << "     </Attribute>\n"
        << "     <Attribute Name=\"mode\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << "      " << item(h5, g + "crack_mode", e.cracks, 1, false) << "\n"
        << "     </Attribute>\n"
        << "     <Attribute Name=\"time\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << "      " << item(h5, g + "crack_time", e.cracks, 1, false) << "\n"
        << "     </Attribute>\n"
        << "    </Grid>\n";
    }
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  return x.str();
}

}  // namespace rockcreep::coupling
