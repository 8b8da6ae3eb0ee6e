// Byte encoding of checkpoint state (internal to fem/): plain values and arrays of them copied byte for
// byte, strings and vectors with a u64 length, in one order for writing and reading.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "fem/checkpoint.h"

namespace rockcreep::fem::detail {

class Writer {
 public:
  std::string out;
  template <class T>
  void block(const T *p, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (n > 0) out.append(reinterpret_cast<const char *>(p), n * sizeof(T));
  }
  template <class T>
  void operator()(const T &v) {
    block(&v, 1);
  }
  void operator()(const std::string &s) {
    (*this)(static_cast<std::uint64_t>(s.size()));
    out.append(s);
  }
  template <class T>
  void operator()(const std::vector<T> &v) {
    (*this)(static_cast<std::uint64_t>(v.size()));
    block(v.data(), v.size());
  }
};

class Reader {
 public:
  Reader(const char *data, std::size_t size) : p_(data), end_(data + size) {}
  bool at_end() const { return p_ == end_; }
  template <class T>
  void block(T *p, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (static_cast<std::size_t>(end_ - p_) / sizeof(T) < n)
      throw CheckpointError("corrupt: the state ends early");
    if (n == 0) return;
    std::memcpy(static_cast<void *>(p), p_, n * sizeof(T));
    p_ += n * sizeof(T);
  }
  template <class T>
  void operator()(T &v) {
    block(&v, 1);
  }
  void operator()(std::string &s) {
    s.resize(count(1));
    block(s.data(), s.size());
  }
  template <class T>
  void operator()(std::vector<T> &v) {
    v.resize(count(sizeof(T)));
    block(v.data(), v.size());
  }

 private:
  std::size_t count(std::size_t min_bytes) {
    std::uint64_t n = 0;
    block(&n, 1);
    if (n > static_cast<std::uint64_t>(end_ - p_) / min_bytes)
      throw CheckpointError("corrupt: a length is too large");
    return static_cast<std::size_t>(n);
  }
  const char *p_, *end_;
};

// The frame of checkpoint.h around a body.
std::string frame_checkpoint(std::uint64_t fingerprint, std::uint64_t case_hash, std::uint64_t ranks,
                             const std::string &body);
// The body of a checked frame (checkpoint_header() has passed).
std::string checkpoint_body(const std::string &bytes);

}  // namespace rockcreep::fem::detail
