#include "coupling/packing.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "coupling/hdf5_table.h"
#include "coupling/units.h"
#include "io/atomic_file.h"

namespace rockcreep::coupling {

namespace {

const char *const kCsvHeader = "x_m,y_m,z_m,radius_m";
const char *const kCsvColumns[4] = {"x_m", "y_m", "z_m", "radius_m"};

std::string trim(const std::string &s) {
  std::size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  std::size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string extension(const std::filesystem::path &p) {
  std::string e = p.extension().string();
  for (char &c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// The checks every ball must pass, whatever the format. Returns an error message or "".
std::string check_ball(const dem::Vec3 &c, double r) {
  const double xyz[3] = {c.x, c.y, c.z};
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(xyz[k]))
      return std::string(kCsvColumns[k]) + " is not finite (" + format_number(xyz[k]) + ")";
  }
  if (!std::isfinite(r)) return "radius_m is not finite (" + format_number(r) + ")";
  if (!(r > 0)) return "radius_m must be > 0, got " + format_number(r);
  return "";
}

}  // namespace

PackingError::PackingError(std::string file, long line, std::string message, bool is_row)
    : std::runtime_error(file + (line < 0 ? "" : (is_row ? ": row " : ":") + std::to_string(line)) + ": " +
                         message),
      file_(std::move(file)),
      line_(line),
      message_(std::move(message)) {}

void check_packing_fills(const dem::Packing &packing, const dem::Specimen &specimen,
                         const std::string &file) {
  constexpr double kPi = 3.14159265358979323846;
  constexpr double kMaxPorosity = 0.8;
  const std::size_t n = packing.radii.size();
  if (n < 2)
    throw PackingError(file, -1,
                       "a packing of " + std::to_string(n) +
                           " ball is no specimen: a specimen is balls bonded to each other (at least 2)");
  double volume = 0;
  for (double r : packing.radii) volume += 4.0 / 3.0 * kPi * r * r * r;
  const double vessel = 0.25 * kPi * specimen.diameter * specimen.diameter * specimen.height;
  const double porosity = 1 - volume / vessel;
  if (!(porosity < kMaxPorosity)) {
    char what[300];
    std::snprintf(
        what, sizeof what,
        "%zu balls fill %.3g%% of the %.4g x %.4g mm specimen (porosity %.4f); a packing must fill at "
        "least %.0f%% (porosity below %.1f): genesis cannot bring sparser balls into contact",
        n, 100 * (1 - porosity), specimen.diameter * 1e3, specimen.height * 1e3, porosity,
        100 * (1 - kMaxPorosity), kMaxPorosity);
    throw PackingError(file, -1, what);
  }
}

bool is_packing_extension(const std::filesystem::path &path) {
  const std::string e = extension(path);
  return e == ".csv" || e == ".h5" || e == ".hdf5";
}

dem::Packing read_packing(const std::filesystem::path &path) {
  // A FIFO or a device would block the read (or never end): only a regular file is a packing.
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw PackingError(path.string(), -1, "not a regular file (a packing is a CSV or HDF5 file)");
  const std::string e = extension(path);
  if (e == ".csv") return read_packing_csv(path);
  if (e == ".h5" || e == ".hdf5") return read_packing_hdf5(path);
  throw PackingError(path.string(), -1, "unknown packing format '" + e + "'; use .csv, .h5 or .hdf5");
}

void write_packing(const std::filesystem::path &path, const dem::Packing &packing) {
  const std::string e = extension(path);
  if (e == ".csv") return write_packing_csv(path, packing);
  if (e == ".h5" || e == ".hdf5") return write_packing_hdf5(path, packing);
  throw PackingError(path.string(), -1, "unknown packing format '" + e + "'; use .csv, .h5 or .hdf5");
}

dem::Packing read_packing_csv(const std::filesystem::path &path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw PackingError(file, -1, "cannot open the packing file");
  dem::Packing p;
  std::string line;
  long line_no = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    if (!header_seen) {
      std::string h;
      for (char c : t) {
        if (c != ' ' && c != '\t') h += c;
      }
      if (h != kCsvHeader) {
        throw PackingError(file, line_no,
                           "expected the header '" + std::string(kCsvHeader) + "', got '" + t + "'");
      }
      header_seen = true;
      continue;
    }
    std::vector<std::string> fields;
    std::stringstream ss(t);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(trim(f));
    if (!t.empty() && t.back() == ',') fields.push_back("");
    if (fields.size() != 4) {
      throw PackingError(
          file, line_no,
          "expected 4 columns (" + std::string(kCsvHeader) + "), got " + std::to_string(fields.size()));
    }
    double v[4];
    for (int k = 0; k < 4; ++k) {
      const char *s = fields[k].c_str();
      char *end = nullptr;
      errno = 0;
      v[k] = std::strtod(s, &end);
      if (fields[k].empty() || *end != '\0') {
        throw PackingError(file, line_no,
                           std::string(kCsvColumns[k]) + ": '" + fields[k] + "' is not a number");
      }
    }
    const dem::Vec3 c{v[0], v[1], v[2]};
    if (std::string err = check_ball(c, v[3]); !err.empty()) throw PackingError(file, line_no, err);
    p.centers.push_back(c);
    p.radii.push_back(v[3]);
  }
  if (!header_seen)
    throw PackingError(file, -1, "empty file; expected the header '" + std::string(kCsvHeader) + "'");
  if (p.radii.empty()) throw PackingError(file, -1, "no balls after the header");
  return p;
}

dem::Packing read_packing_hdf5(const std::filesystem::path &path) {
  const std::string file = path.string();
  dem::Packing p;
  try {
    H5Id f = open_h5_file(path);
    for (const char *name : {"centers", "radii"}) {
      if (!h5_exists(f, name)) {
        throw PackingError(file, -1,
                           std::string("no dataset '") + name + "' (expected centers N x 3 and radii N)");
      }
    }
    std::vector<hsize_t> cdims, rdims;
    std::vector<double> centers = read_dataset(f, "centers", cdims);
    std::vector<double> radii = read_dataset(f, "radii", rdims);
    if (cdims.size() != 2 || cdims[1] != 3) throw PackingError(file, -1, "dataset 'centers' must be N x 3");
    if (rdims.size() != 1) throw PackingError(file, -1, "dataset 'radii' must be 1-D");
    if (rdims[0] != cdims[0]) {
      throw PackingError(
          file, -1,
          "'centers' has " + std::to_string(cdims[0]) + " rows but 'radii' has " + std::to_string(rdims[0]));
    }
    if (rdims[0] == 0) throw PackingError(file, -1, "no balls");
    for (std::size_t i = 0; i < radii.size(); ++i) {
      const dem::Vec3 c{centers[3 * i], centers[3 * i + 1], centers[3 * i + 2]};
      if (std::string err = check_ball(c, radii[i]); !err.empty()) {
        throw PackingError(file, static_cast<long>(i), err, true);
      }
      p.centers.push_back(c);
      p.radii.push_back(radii[i]);
    }
  } catch (const Hdf5Error &e) {
    throw PackingError(file, -1, e.what());
  }
  return p;
}

void write_packing_csv(const std::filesystem::path &path, const dem::Packing &packing) {
  std::string out = std::string(kCsvHeader) + "\n";
  for (std::size_t i = 0; i < packing.radii.size(); ++i) {
    const dem::Vec3 &c = packing.centers.at(i);
    out += format_number(c.x) + "," + format_number(c.y) + "," + format_number(c.z) + "," +
           format_number(packing.radii[i]) + "\n";
  }
  io::write_file_atomically(path, out);
}

void write_packing_hdf5(const std::filesystem::path &path, const dem::Packing &packing) {
  const hsize_t n = packing.radii.size();
  std::vector<double> centers;
  centers.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const dem::Vec3 &c = packing.centers.at(i);
    centers.insert(centers.end(), {c.x, c.y, c.z});
  }
  const std::filesystem::path part = io::part_path(path);
  try {
    H5Id f = create_h5_file(part);
    write_dataset(f, "centers", {n, 3}, centers.data());
    write_dataset(f, "radii", {n}, packing.radii.data());
    write_string_attribute(f, "units", "m");
    if (f.close() < 0) throw Hdf5Error("HDF5: cannot close " + part.string());
  } catch (const Hdf5Error &) {
    std::error_code ec;
    std::filesystem::remove(part, ec);  // a file that could not be written whole is no packing
    throw;
  }
  io::commit_part(path);
}

}  // namespace rockcreep::coupling
