// HDF5 helpers (C API): owned handles, string attributes, whole datasets, and column tables that stream
// rows to disk. A table is a group with one 1-D dataset per column (each with a `units` attribute) and a
// `columns` attribute giving the column order.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace rockcreep::coupling {

struct Hdf5Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// An HDF5 identifier that closes itself. Move-only.
class H5Id {
 public:
  H5Id() = default;
  H5Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  H5Id(H5Id &&o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  H5Id &operator=(H5Id &&o) noexcept;
  H5Id(const H5Id &) = delete;
  H5Id &operator=(const H5Id &) = delete;
  ~H5Id() { reset(); }
  void reset();
  // Closes now and returns the close function's status (reset() ignores it). A file whose H5Fclose fails
  // (its last metadata could not be written: a full disk) counts as closed here: HDF5 has freed it.
  herr_t close();
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// Turns off HDF5's automatic error printing (errors become Hdf5Error exceptions instead).
void hdf5_quiet();

// For a program's main(), before any other HDF5 call: HDF5 installs no exit handler. HDF5 1.10 keeps the
// identifier of a file whose H5Fclose failed (a full disk) after freeing the file, and its exit handler
// then closes it again and crashes; without the handler a process that met a full disk exits with its
// own status. Every file is closed explicitly (H5Id), so the handler has nothing else to do.
void hdf5_no_exit_handler();

// Truncates. lock = false lets other processes read the file while it is written (after each flush).
H5Id create_h5_file(const std::filesystem::path &path, bool lock = true);
H5Id open_h5_file(const std::filesystem::path &path);  // read-only; throws if missing or not HDF5
H5Id create_group(hid_t loc, const std::string &name);
H5Id open_group(hid_t loc, const std::string &name);
bool h5_exists(hid_t loc, const std::string &name);

void write_string_attribute(hid_t obj, const std::string &name, const std::string &value);
void write_string_list_attribute(hid_t obj, const std::string &name, const std::vector<std::string> &values);
std::string read_string_attribute(hid_t obj, const std::string &name);
std::vector<std::string> read_string_list_attribute(hid_t obj, const std::string &name);

// Whole datasets of shape `dims` (row-major).
void write_dataset(hid_t loc, const std::string &name, const std::vector<hsize_t> &dims, const double *data);
void write_dataset(hid_t loc, const std::string &name, const std::vector<hsize_t> &dims,
                   const std::int64_t *data);
std::vector<double> read_dataset(hid_t loc, const std::string &name, std::vector<hsize_t> &dims);
// A 1-D dataset of bytes (unsigned 8-bit): an opaque blob such as an encoded engine state.
void write_bytes_dataset(hid_t loc, const std::string &name, const std::string &bytes);
std::string read_bytes_dataset(hid_t loc, const std::string &name);

enum class ColumnType { Double, Int64 };

struct Column {
  std::string name;
  std::string units;  // "s", "Pa", "1" for dimensionless
  ColumnType type = ColumnType::Double;
};

// Appends rows to a table group; rows are buffered and written in chunks (flush() writes them now).
class Hdf5TableWriter {
 public:
  // Creates group `group` under `loc` (not owned; must outlive this writer).
  Hdf5TableWriter(hid_t loc, const std::string &group, std::vector<Column> columns, hsize_t chunk_rows = 512);
  ~Hdf5TableWriter();
  Hdf5TableWriter(const Hdf5TableWriter &) = delete;
  Hdf5TableWriter &operator=(const Hdf5TableWriter &) = delete;

  const std::vector<Column> &columns() const { return columns_; }
  // One value per column, in column order (Int64 columns take the value rounded).
  void append(const std::vector<double> &row);
  void flush();
  std::size_t rows() const { return written_ + buffered_; }

 private:
  void write_buffered();  // the buffered rows, column by column; throws on the first failure

  std::vector<Column> columns_;
  H5Id group_;
  std::vector<H5Id> datasets_;
  std::vector<std::vector<double>> buffer_;  // per column
  hsize_t chunk_rows_;
  std::size_t written_ = 0, buffered_ = 0;
};

// A table read back whole.
struct Hdf5Table {
  std::vector<std::string> columns;                 // from the `columns` attribute
  std::map<std::string, std::vector<double>> data;  // column -> values
  std::map<std::string, std::string> units;         // column -> `units` attribute
};
Hdf5Table read_hdf5_table(const std::filesystem::path &file, const std::string &group);

// A file written under part_path(path) and renamed to `path` by commit(). Tables stream into it;
// flush_if_due() flushes buffered rows and the file to disk at most every `flush_interval_s`. The file
// is not locked, so a reader can follow a running job (it sees the state of the last flush); it is
// flushed when created and when a table is added, so h5py can open it from the start (a killed run leaves
// a readable .part file with the tables as of the last flush).
class Hdf5StreamFile {
 public:
  explicit Hdf5StreamFile(std::filesystem::path path, double flush_interval_s = 2.0);
  ~Hdf5StreamFile();  // without commit(): closes, leaving the .part file
  Hdf5StreamFile(const Hdf5StreamFile &) = delete;
  Hdf5StreamFile &operator=(const Hdf5StreamFile &) = delete;

  hid_t id() const { return file_; }
  const std::filesystem::path &path() const { return path_; }
  Hdf5TableWriter &add_table(const std::string &group, std::vector<Column> columns);
  Hdf5TableWriter &table(const std::string &group);
  bool has_table(const std::string &group) const { return tables_.count(group) != 0; }
  void flush();
  void flush_if_due();
  // Flushes, closes and renames to the final name.
  void commit();
  // Closes without renaming (the .part file stays). Every handle is released even when writing the last
  // rows or closing fails (then it throws Hdf5Error after releasing them); a second close() does nothing.
  void close();

 private:
  std::filesystem::path path_;
  double flush_interval_s_;
  double last_flush_;
  H5Id file_;
  std::map<std::string, std::unique_ptr<Hdf5TableWriter>> tables_;
};

}  // namespace rockcreep::coupling
