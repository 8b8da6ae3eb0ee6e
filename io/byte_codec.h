// Byte encoding shared by the engines' checkpoints and stored specimens: values copied byte for byte,
// strings and arrays behind a u64 length, read back with every length checked against what is left.
// The DEM and FEM codecs derive from these and add the types they store; a reader throws `Error` (the
// engine's checkpoint error) on a short or corrupt input.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

namespace rockcreep::io {

class ByteWriter {
 public:
  std::string out;

  template <class T>
  void block(const T *p, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (n > 0)
      out.append(reinterpret_cast<const char *>(p), n * sizeof(T));  // an empty vector's data() may be null
  }
  void length(std::size_t n) {
    const auto v = static_cast<std::uint64_t>(n);
    block(&v, 1);
  }
  void string(const std::string &s) {
    length(s.size());
    out.append(s);
  }
};

template <class Error>
class ByteReader {
 public:
  ByteReader(const char *data, std::size_t size) : p_(data), end_(data + size) {}
  bool at_end() const { return p_ == end_; }

  template <class T>
  void block(T *p, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (static_cast<std::size_t>(end_ - p_) / sizeof(T) < n) throw Error("corrupt: the state ends early");
    if (n == 0) return;  // an empty vector's data() may be null
    std::memcpy(static_cast<void *>(p), p_, n * sizeof(T));
    p_ += n * sizeof(T);
  }
  // An element count, checked against what is left (each element takes at least `min_bytes`).
  std::size_t length(std::size_t min_bytes) {
    std::uint64_t n = 0;
    block(&n, 1);
    if (n > static_cast<std::uint64_t>(end_ - p_) / min_bytes) throw Error("corrupt: a length is too large");
    return static_cast<std::size_t>(n);
  }
  void string(std::string &s) {
    s.resize(length(1));
    block(s.data(), s.size());
  }

 private:
  const char *p_, *end_;
};

}  // namespace rockcreep::io
