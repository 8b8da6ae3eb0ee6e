#include "coupling/specimen_store.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "coupling/hdf5_table.h"
#include "coupling/version.h"
#include "io/atomic_file.h"

namespace rockcreep::coupling {

namespace {
constexpr const char *kFormat = "rockcreep bonded specimen 1";
}

std::string hex16(std::uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

SpecimenStore::SpecimenStore(std::filesystem::path dir, std::function<void(const std::string &)> log)
    : dir_(std::move(dir)), log_(std::move(log)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec || !std::filesystem::is_directory(dir_))
    throw std::runtime_error("specimen store: cannot create the folder " + dir_.string() +
                             (ec ? ": " + ec.message() : ""));
}

SpecimenStore::~SpecimenStore() { release(); }

std::uint64_t SpecimenStore::file_key(std::uint64_t specimen_fingerprint) {
  const std::string id = build_id();
  std::uint64_t h = dem::fnv1a64(&specimen_fingerprint, sizeof specimen_fingerprint);
  return dem::fnv1a64(id.data(), id.size(), h);
}

std::filesystem::path SpecimenStore::file_in(const std::filesystem::path &dir,
                                             std::uint64_t specimen_fingerprint) {
  return dir / (hex16(file_key(specimen_fingerprint)) + ".h5");
}

void SpecimenStore::release() {
  if (lock_fd_ < 0) return;
  ::flock(lock_fd_, LOCK_UN);
  ::close(lock_fd_);
  lock_fd_ = -1;
}

bool SpecimenStore::find(std::uint64_t fingerprint, dem::BondedSpecimen &out) {
  release();
  reused_ = false;
  last_key_ = fingerprint;
  const std::filesystem::path path = file(fingerprint);
  std::filesystem::path lock = path;
  lock.replace_extension(".lock");
  auto try_read = [&]() {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return false;
    try {
      H5Id f = open_h5_file(path);
      if (read_string_attribute(f, "format") != kFormat) throw Hdf5Error("not a stored specimen");
      dem::BondedSpecimen s = dem::decode_specimen(read_bytes_dataset(f, "specimen"));
      if (s.key != fingerprint) throw Hdf5Error("it holds the specimen of another configuration");
      out = std::move(s);
      return true;
    } catch (const std::exception &e) {
      std::filesystem::path bad = path;
      bad += ".bad";
      std::filesystem::rename(path, bad, ec);
      if (log_)
        log_("specimen store: " + path.string() + " is unusable (" + e.what() + "); set aside as " +
             bad.string() + ", building the specimen again");
      return false;
    }
  };
  auto reused = [&]() {
    if (log_) log_("specimen store: the specimen is " + path.string());
    return reused_ = true;
  };
  if (try_read()) return reused();
  // Missing: take the key's lock; if another process held it, it may have stored the specimen meanwhile.
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0)
    throw std::runtime_error("specimen store: cannot open " + lock.string() + ": " + std::strerror(errno));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    if (log_) log_("specimen store: another run is building " + path.string() + ": waiting for it");
    while (::flock(lock_fd_, LOCK_EX) != 0) {
      if (errno != EINTR)
        throw std::runtime_error("specimen store: cannot lock " + lock.string() + ": " +
                                 std::strerror(errno));
    }
  }
  if (try_read()) {
    release();
    return reused();
  }
  return false;
}

void SpecimenStore::put(const dem::BondedSpecimen &s, const std::string &summary) {
  const std::filesystem::path path = file(s.key), part = io::part_path(path);
  try {
    {
      H5Id f = create_h5_file(part);
      write_string_attribute(f, "format", kFormat);
      write_string_attribute(f, "key", hex16(file_key(s.key)));
      write_string_attribute(f, "specimen_fingerprint", hex16(s.key));
      write_string_attribute(f, "build", build_id());
      write_string_attribute(f, "summary", summary);
      write_string_list_attribute(f, "log", s.log);
      write_bytes_dataset(f, "specimen", dem::encode_specimen(s));
      if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) throw Hdf5Error("cannot flush " + part.string());
    }
    io::commit_part(path);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(part, ec);
    release();
    throw;
  }
  release();
}

}  // namespace rockcreep::coupling
