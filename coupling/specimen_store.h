// The specimen store: bonded DEM specimens (dem::BondedSpecimen: genesis, bonding and the relaxation after
// bonding) kept on disk, so that the cases of a study, and studies, that start from the same specimen
// build it once. Content-addressed: the specimen of a configuration is <dir>/<key>.h5, where key (16 hex
// digits) hashes dem::specimen_fingerprint() with build_id(), since another build of the code (another
// commit, compiler or flags) may build a specimen that differs in the last bit.
//
// File layout (HDF5):
//   dataset  specimen  uint8[N]  dem::encode_specimen() bytes (framed, with their own checksum)
//   attrs    format    "rockcreep bonded specimen 1"
//            key       the file's key; specimen_fingerprint  the DEM's key (16 hex digits each)
//            build     build_id() of the build that made it
//            summary   one line: size, seed, balls, bonds, porosity
//            log       what genesis logged (string list)
//
// Two processes that need the same missing specimen do not both build it: find() takes an exclusive lock
// on <dir>/<key>.lock on a miss and the caller holds it until put() (or release(), or its end); a second
// find() of that key waits for the lock, then reads the stored file. A file that cannot be read or does not
// decode is reported, set aside as <key>.h5.bad and built again.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "dem/checkpoint.h"

namespace rockcreep::coupling {

class SpecimenStore {
 public:
  // Creates `dir` if it is missing; throws std::runtime_error if it cannot.
  explicit SpecimenStore(std::filesystem::path dir, std::function<void(const std::string &)> log = {});
  ~SpecimenStore();
  SpecimenStore(const SpecimenStore &) = delete;
  SpecimenStore &operator=(const SpecimenStore &) = delete;

  const std::filesystem::path &dir() const { return dir_; }
  static std::uint64_t file_key(std::uint64_t specimen_fingerprint);
  // The stored file of that specimen in a store folder `dir` (<key>.h5), and in this store.
  static std::filesystem::path file_in(const std::filesystem::path &dir, std::uint64_t specimen_fingerprint);
  std::filesystem::path file(std::uint64_t specimen_fingerprint) const {
    return file_in(dir_, specimen_fingerprint);
  }

  // The stored specimen of this fingerprint into `out` (true), or false: then this store holds the key's
  // lock until put() or release(), and the caller is to build the specimen.
  bool find(std::uint64_t specimen_fingerprint, dem::BondedSpecimen &out);
  // Stores the specimen (atomically: <key>.h5.part, then renamed) and releases the lock; on a failure
  // (a full disk) throws, with the lock released and no file left.
  void put(const dem::BondedSpecimen &specimen, const std::string &summary);
  void release();

  bool reused() const { return reused_; }  // the last find() found the specimen
  std::uint64_t last_key() const { return last_key_; }

 private:
  std::filesystem::path dir_;
  std::function<void(const std::string &)> log_;
  int lock_fd_ = -1;
  bool reused_ = false;
  std::uint64_t last_key_ = 0;
};

std::string hex16(std::uint64_t v);

}  // namespace rockcreep::coupling
