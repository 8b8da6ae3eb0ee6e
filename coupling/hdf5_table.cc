#include "coupling/hdf5_table.h"

#include <chrono>
#include <cmath>

#include "io/atomic_file.h"

namespace rockcreep::coupling {

namespace {

// The system's reason for the error HDF5 has just reported, when one is on its error stack (the file
// driver records errno's message: "No space left on device"), else "".
std::string system_reason() {
  std::string reason;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned, const H5E_error2_t *e, void *out) -> herr_t {
        const std::string desc = e->desc ? e->desc : "";
        const std::string key = "error message = '";
        const std::size_t b = desc.find(key);
        if (b == std::string::npos) return 0;
        const std::size_t e_ = desc.find('\'', b + key.size());
        *static_cast<std::string *>(out) = desc.substr(b + key.size(), e_ - b - key.size());
        return 1;  // the innermost one is enough
      },
      &reason);
  return reason;
}

[[noreturn]] void fail(const std::string &what) {
  const std::string reason = system_reason();
  throw Hdf5Error("HDF5: cannot " + what + (reason.empty() ? "" : ": " + reason));
}

hid_t check(hid_t id, const std::string &what) {
  if (id < 0) fail(what);
  return id;
}
void check_status(herr_t status, const std::string &what) {
  if (status < 0) fail(what);
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

H5Id varlen_string_type() {
  H5Id t(check(H5Tcopy(H5T_C_S1), "copy string type"), H5Tclose);
  check_status(H5Tset_size(t, H5T_VARIABLE), "set string size");
  check_status(H5Tset_cset(t, H5T_CSET_UTF8), "set string charset");
  return t;
}

H5Id open_attribute(hid_t obj, const std::string &name) {
  if (H5Aexists(obj, name.c_str()) <= 0) throw Hdf5Error("HDF5: no attribute '" + name + "'");
  return H5Id(check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "open attribute " + name), H5Aclose);
}

// Reads all strings of an attribute, fixed-length or variable-length.
std::vector<std::string> read_strings(hid_t obj, const std::string &name) {
  H5Id attr = open_attribute(obj, name);
  H5Id file_type(check(H5Aget_type(attr), "get attribute type"), H5Tclose);
  if (H5Tget_class(file_type) != H5T_STRING)
    throw Hdf5Error("HDF5: attribute '" + name + "' is not a string");
  H5Id space(check(H5Aget_space(attr), "get attribute space"), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<std::string> out;
  if (H5Tis_variable_str(file_type) > 0) {
    H5Id mem = varlen_string_type();
    std::vector<char *> ptrs(static_cast<std::size_t>(n), nullptr);
    check_status(H5Aread(attr, mem, ptrs.data()), "read attribute " + name);
    for (char *p : ptrs) {
      out.emplace_back(p ? p : "");
      H5free_memory(p);
    }
  } else {
    const std::size_t size = H5Tget_size(file_type);
    H5Id mem(check(H5Tcopy(H5T_C_S1), "copy string type"), H5Tclose);
    H5Tset_size(mem, size);
    std::vector<char> buf(size * static_cast<std::size_t>(n));
    check_status(H5Aread(attr, mem, buf.data()), "read attribute " + name);
    for (hssize_t i = 0; i < n; ++i) {
      std::string s(buf.data() + i * size, size);
      out.push_back(s.substr(0, s.find('\0')));
    }
  }
  return out;
}

template <class T>
void write_dataset_impl(hid_t loc, const std::string &name, const std::vector<hsize_t> &dims, const T *data,
                        hid_t file_type, hid_t mem_type) {
  H5Id space(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "create dataspace"),
             H5Sclose);
  H5Id ds(check(H5Dcreate2(loc, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                "create dataset " + name),
          H5Dclose);
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  if (count > 0)
    check_status(H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write dataset " + name);
}

}  // namespace

H5Id &H5Id::operator=(H5Id &&o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
  }
  return *this;
}

void H5Id::reset() { close(); }

herr_t H5Id::close() {
  herr_t status = 0;
  if (id_ >= 0 && close_) status = close_(id_);
  id_ = -1;
  return status;
}

void hdf5_no_exit_handler() { H5dont_atexit(); }

void hdf5_quiet() {
  static const bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

H5Id create_h5_file(const std::filesystem::path &path, bool lock) {
  hdf5_quiet();
  H5Id fapl(check(H5Pcreate(H5P_FILE_ACCESS), "create file access list"), H5Pclose);
  // Unlocked, another process (h5py, a monitoring script) can read what has been flushed so far.
  if (!lock) check_status(H5Pset_file_locking(fapl, false, true), "disable file locking");
  return H5Id(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), "create " + path.string()),
              H5Fclose);
}

H5Id open_h5_file(const std::filesystem::path &path) {
  hdf5_quiet();
  if (!std::filesystem::exists(path)) throw Hdf5Error(path.string() + ": no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw Hdf5Error(path.string() + ": not an HDF5 file");
  return H5Id(check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + path.string()), H5Fclose);
}

H5Id create_group(hid_t loc, const std::string &name) {
  return H5Id(
      check(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create group " + name),
      H5Gclose);
}

H5Id open_group(hid_t loc, const std::string &name) {
  if (!h5_exists(loc, name)) throw Hdf5Error("HDF5: no group '" + name + "'");
  return H5Id(check(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), "open group " + name), H5Gclose);
}

bool h5_exists(hid_t loc, const std::string &name) {
  // Check each component so that a missing parent is not an error.
  if (name.empty()) return false;
  std::string partial;
  std::size_t b = name.front() == '/' ? 1 : 0;
  if (b == 1) partial = "/";
  while (b <= name.size()) {
    std::size_t e = name.find('/', b);
    if (e == std::string::npos) e = name.size();
    partial += name.substr(b, e - b);
    if (H5Lexists(loc, partial.c_str(), H5P_DEFAULT) <= 0) return false;
    partial += "/";
    b = e + 1;
  }
  return true;
}

void write_string_attribute(hid_t obj, const std::string &name, const std::string &value) {
  H5Id type = varlen_string_type();
  H5Id space(check(H5Screate(H5S_SCALAR), "create scalar space"), H5Sclose);
  H5Id attr(
      check(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), "create attribute " + name),
      H5Aclose);
  const char *p = value.c_str();
  check_status(H5Awrite(attr, type, &p), "write attribute " + name);
}

void write_string_list_attribute(hid_t obj, const std::string &name, const std::vector<std::string> &values) {
  H5Id type = varlen_string_type();
  const hsize_t n = values.size();
  H5Id space(check(H5Screate_simple(1, &n, nullptr), "create space"), H5Sclose);
  H5Id attr(
      check(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), "create attribute " + name),
      H5Aclose);
  std::vector<const char *> ptrs;
  for (const std::string &s : values) ptrs.push_back(s.c_str());
  check_status(H5Awrite(attr, type, ptrs.data()), "write attribute " + name);
}

std::string read_string_attribute(hid_t obj, const std::string &name) {
  std::vector<std::string> all = read_strings(obj, name);
  if (all.size() != 1) throw Hdf5Error("HDF5: attribute '" + name + "' is not a single string");
  return all.front();
}

std::vector<std::string> read_string_list_attribute(hid_t obj, const std::string &name) {
  return read_strings(obj, name);
}

void write_dataset(hid_t loc, const std::string &name, const std::vector<hsize_t> &dims, const double *data) {
  write_dataset_impl(loc, name, dims, data, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
}

void write_dataset(hid_t loc, const std::string &name, const std::vector<hsize_t> &dims,
                   const std::int64_t *data) {
  write_dataset_impl(loc, name, dims, data, H5T_STD_I64LE, H5T_NATIVE_INT64);
}

std::vector<double> read_dataset(hid_t loc, const std::string &name, std::vector<hsize_t> &dims) {
  if (!h5_exists(loc, name)) throw Hdf5Error("no dataset '" + name + "'");
  H5Id ds(check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "open dataset " + name), H5Dclose);
  H5Id space(check(H5Dget_space(ds), "get dataspace"), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space);
  dims.assign(static_cast<std::size_t>(std::max(rank, 0)), 0);
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Id type(check(H5Dget_type(ds), "get type"), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type);
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) throw Hdf5Error("dataset '" + name + "' is not numeric");
  std::vector<double> out(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)));
  if (!out.empty()) {
    check_status(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), "read " + name);
  }
  return out;
}

void write_bytes_dataset(hid_t loc, const std::string &name, const std::string &bytes) {
  write_dataset_impl(loc, name, {static_cast<hsize_t>(bytes.size())},
                     reinterpret_cast<const unsigned char *>(bytes.data()), H5T_STD_U8LE, H5T_NATIVE_UCHAR);
}

std::string read_bytes_dataset(hid_t loc, const std::string &name) {
  if (!h5_exists(loc, name)) throw Hdf5Error("no dataset '" + name + "'");
  H5Id ds(check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "open dataset " + name), H5Dclose);
  H5Id space(check(H5Dget_space(ds), "get dataspace"), H5Sclose);
  H5Id type(check(H5Dget_type(ds), "get type"), H5Tclose);
  if (H5Sget_simple_extent_ndims(space) != 1 || H5Tget_class(type) != H5T_INTEGER || H5Tget_size(type) != 1)
    throw Hdf5Error("dataset '" + name + "' is not a 1-D byte array");
  std::string out(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space)), '\0');
  if (!out.empty())
    check_status(H5Dread(ds, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), "read " + name);
  return out;
}

// ---- Hdf5TableWriter -------------------------------------------------------------------------------

Hdf5TableWriter::Hdf5TableWriter(hid_t loc, const std::string &group, std::vector<Column> columns,
                                 hsize_t chunk_rows)
    : columns_(std::move(columns)), group_(create_group(loc, group)), chunk_rows_(chunk_rows) {
  std::vector<std::string> names;
  for (const Column &c : columns_) {
    const hsize_t zero = 0, unlimited = H5S_UNLIMITED;
    H5Id space(check(H5Screate_simple(1, &zero, &unlimited), "create space"), H5Sclose);
    H5Id dcpl(check(H5Pcreate(H5P_DATASET_CREATE), "create property list"), H5Pclose);
    check_status(H5Pset_chunk(dcpl, 1, &chunk_rows_), "set chunk");
    const hid_t type = c.type == ColumnType::Double ? H5T_IEEE_F64LE : H5T_STD_I64LE;
    H5Id ds(check(H5Dcreate2(group_, c.name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                  "create dataset " + group + "/" + c.name),
            H5Dclose);
    write_string_attribute(ds, "units", c.units);
    datasets_.push_back(std::move(ds));
    names.push_back(c.name);
  }
  write_string_list_attribute(group_, "columns", names);
  buffer_.resize(columns_.size());
}

Hdf5TableWriter::~Hdf5TableWriter() {
  try {
    flush();
  } catch (...) {
    // A destructor must not throw; an explicit flush() reports the error.
  }
}

void Hdf5TableWriter::append(const std::vector<double> &row) {
  if (row.size() != columns_.size()) {
    throw Hdf5Error("table row has " + std::to_string(row.size()) + " values for " +
                    std::to_string(columns_.size()) + " columns");
  }
  for (std::size_t c = 0; c < row.size(); ++c) buffer_[c].push_back(row[c]);
  ++buffered_;
  if (buffered_ >= chunk_rows_) flush();
}

void Hdf5TableWriter::flush() {
  if (buffered_ == 0) return;
  try {
    write_buffered();
  } catch (...) {
    // Rows the file could not take (a full disk) are dropped: the columns that took them and those that
    // did not must not be written again out of step.
    for (auto &b : buffer_) b.clear();
    buffered_ = 0;
    throw;
  }
  written_ += buffered_;
  buffered_ = 0;
}

void Hdf5TableWriter::write_buffered() {
  const hsize_t start = written_, count = buffered_, total = written_ + buffered_;
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    const hid_t ds = datasets_[c];
    check_status(H5Dset_extent(ds, &total), "extend " + columns_[c].name);
    H5Id file_space(check(H5Dget_space(ds), "get space"), H5Sclose);
    check_status(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, &start, nullptr, &count, nullptr),
                 "select rows");
    H5Id mem_space(check(H5Screate_simple(1, &count, nullptr), "create space"), H5Sclose);
    if (columns_[c].type == ColumnType::Double) {
      check_status(H5Dwrite(ds, H5T_NATIVE_DOUBLE, mem_space, file_space, H5P_DEFAULT, buffer_[c].data()),
                   "write " + columns_[c].name);
    } else {
      std::vector<std::int64_t> ints(buffer_[c].size());
      for (std::size_t i = 0; i < ints.size(); ++i)
        ints[i] = static_cast<std::int64_t>(std::llround(buffer_[c][i]));
      check_status(H5Dwrite(ds, H5T_NATIVE_INT64, mem_space, file_space, H5P_DEFAULT, ints.data()),
                   "write " + columns_[c].name);
    }
    buffer_[c].clear();
  }
}

Hdf5Table read_hdf5_table(const std::filesystem::path &file, const std::string &group) {
  H5Id f = open_h5_file(file);
  H5Id g = open_group(f, group);
  Hdf5Table t;
  t.columns = read_string_list_attribute(g, "columns");
  for (const std::string &c : t.columns) {
    std::vector<hsize_t> dims;
    t.data[c] = read_dataset(g, c, dims);
    H5Id ds(check(H5Dopen2(g, c.c_str(), H5P_DEFAULT), "open dataset " + c), H5Dclose);
    t.units[c] = read_string_attribute(ds, "units");
  }
  return t;
}

// ---- Hdf5StreamFile --------------------------------------------------------------------------------

Hdf5StreamFile::Hdf5StreamFile(std::filesystem::path path, double flush_interval_s)
    : path_(std::move(path)),
      flush_interval_s_(flush_interval_s),
      last_flush_(now_s()),
      file_(create_h5_file(io::part_path(path_), false)) {
  // Until its first flush the file on disk is a bare superblock that no reader can open.
  flush();
}

Hdf5StreamFile::~Hdf5StreamFile() {
  try {
    close();
  } catch (...) {
  }
}

Hdf5TableWriter &Hdf5StreamFile::add_table(const std::string &group, std::vector<Column> columns) {
  auto &slot = tables_[group];
  slot = std::make_unique<Hdf5TableWriter>(file_, group, std::move(columns));
  flush();  // a reader sees the (empty) table at once
  return *slot;
}

Hdf5TableWriter &Hdf5StreamFile::table(const std::string &group) {
  auto it = tables_.find(group);
  if (it == tables_.end()) throw Hdf5Error("no table '" + group + "' in " + path_.string());
  return *it->second;
}

void Hdf5StreamFile::flush() {
  if (file_.get() < 0) return;
  try {
    for (auto &[name, t] : tables_) t->flush();
  } catch (const Hdf5Error &e) {
    throw Hdf5Error(std::string(e.what()) + " in " + io::part_path(path_).string());
  }
  check_status(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush " + io::part_path(path_).string());
  last_flush_ = now_s();
}

void Hdf5StreamFile::flush_if_due() {
  if (now_s() - last_flush_ >= flush_interval_s_) flush();
}

void Hdf5StreamFile::close() {
  if (file_.get() < 0) return;
  std::string error;
  try {
    for (auto &[name, t] : tables_) t->flush();
  } catch (const Hdf5Error &e) {
    error = e.what();
  }
  tables_.clear();  // each table's destructor closes its datasets and group, without throwing
  if (file_.close() < 0 && error.empty()) {
    const std::string reason = system_reason();
    error = "HDF5: cannot close " + io::part_path(path_).string() + (reason.empty() ? "" : ": " + reason);
  }
  if (!error.empty()) throw Hdf5Error(error);
}

void Hdf5StreamFile::commit() {
  flush();
  close();
  io::commit_part(path_);
}

}  // namespace rockcreep::coupling
