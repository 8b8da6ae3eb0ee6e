// A small JSON writer (no dependency): objects, arrays, numbers, strings, booleans, null; pretty-printed.
// Non-finite numbers are written as null (JSON has no NaN or infinity).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rockcreep::coupling {

class JsonWriter {
 public:
  JsonWriter &begin_object();
  JsonWriter &end_object();
  JsonWriter &begin_array();
  JsonWriter &end_array();
  JsonWriter &key(const std::string &k);  // inside an object, before each value
  JsonWriter &value(double x);
  JsonWriter &value(std::int64_t x);
  JsonWriter &value(int x) { return value(static_cast<std::int64_t>(x)); }
  JsonWriter &value(bool b);
  JsonWriter &value(const std::string &s);
  JsonWriter &value(const char *s) { return value(std::string(s)); }
  JsonWriter &null();
  // key(k).value(v)
  template <class T>
  JsonWriter &field(const std::string &k, const T &v) {
    key(k);
    return value(v);
  }

  // The document; throws std::logic_error if objects or arrays are still open.
  std::string str() const;

  static std::string quote(const std::string &s);

 private:
  void before_value();
  void newline();
  struct Level {
    bool object;
    int count;
  };
  std::vector<Level> stack_;
  std::string out_;
  bool after_key_ = false;
};

}  // namespace rockcreep::coupling
