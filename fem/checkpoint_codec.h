// Byte encoding of checkpoint state (internal to fem/): plain values and arrays of them copied byte for
// byte, strings and vectors with a u64 length, in one order for writing and reading.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fem/checkpoint.h"
#include "io/byte_codec.h"

namespace rockcreep::fem::detail {

class Writer : public io::ByteWriter {
 public:
  template <class T>
  void operator()(const T &v) {
    block(&v, 1);
  }
  void operator()(const std::string &s) { string(s); }
  template <class T>
  void operator()(const std::vector<T> &v) {
    length(v.size());
    block(v.data(), v.size());
  }
};

class Reader : public io::ByteReader<CheckpointError> {
 public:
  using ByteReader::ByteReader;
  template <class T>
  void operator()(T &v) {
    block(&v, 1);
  }
  void operator()(std::string &s) { string(s); }
  template <class T>
  void operator()(std::vector<T> &v) {
    v.resize(length(sizeof(T)));
    block(v.data(), v.size());
  }
};

// The frame of checkpoint.h around a body.
std::string frame_checkpoint(std::uint64_t fingerprint, std::uint64_t case_hash, std::uint64_t ranks,
                             const std::string &body);
// The body of a checked frame (checkpoint_header() has passed).
std::string checkpoint_body(const std::string &bytes);

}  // namespace rockcreep::fem::detail
