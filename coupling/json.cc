#include "coupling/json.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "coupling/units.h"

namespace rockcreep::coupling {

std::string JsonWriter::quote(const std::string &s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

void JsonWriter::newline() {
  out_ += '\n';
  out_.append(2 * stack_.size(), ' ');
}

void JsonWriter::before_value() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (stack_.empty()) {
    if (!out_.empty()) throw std::logic_error("JSON: a second top-level value");
    return;
  }
  if (stack_.back().object) throw std::logic_error("JSON: a value in an object needs a key");
  if (stack_.back().count++ > 0) out_ += ',';
  newline();
}

JsonWriter &JsonWriter::key(const std::string &k) {
  if (stack_.empty() || !stack_.back().object || after_key_)
    throw std::logic_error("JSON: key outside an object");
  if (stack_.back().count++ > 0) out_ += ',';
  newline();
  out_ += quote(k) + ": ";
  after_key_ = true;
  return *this;
}

JsonWriter &JsonWriter::begin_object() {
  before_value();
  out_ += '{';
  stack_.push_back({true, 0});
  return *this;
}

JsonWriter &JsonWriter::begin_array() {
  before_value();
  out_ += '[';
  stack_.push_back({false, 0});
  return *this;
}

JsonWriter &JsonWriter::end_object() {
  if (stack_.empty() || !stack_.back().object || after_key_)
    throw std::logic_error("JSON: unbalanced end_object");
  const bool empty = stack_.back().count == 0;
  stack_.pop_back();
  if (!empty) newline();
  out_ += '}';
  return *this;
}

JsonWriter &JsonWriter::end_array() {
  if (stack_.empty() || stack_.back().object) throw std::logic_error("JSON: unbalanced end_array");
  const bool empty = stack_.back().count == 0;
  stack_.pop_back();
  if (!empty) newline();
  out_ += ']';
  return *this;
}

JsonWriter &JsonWriter::value(double x) {
  before_value();
  if (!std::isfinite(x)) {
    out_ += "null";
  } else {
    std::string s = format_number(x);
    out_ += s;
  }
  return *this;
}

JsonWriter &JsonWriter::value(std::int64_t x) {
  before_value();
  out_ += std::to_string(x);
  return *this;
}

JsonWriter &JsonWriter::value(bool b) {
  before_value();
  out_ += b ? "true" : "false";
  return *this;
}

JsonWriter &JsonWriter::value(const std::string &s) {
  before_value();
  out_ += quote(s);
  return *this;
}

JsonWriter &JsonWriter::null() {
  before_value();
  out_ += "null";
  return *this;
}

std::string JsonWriter::str() const {
  if (!stack_.empty() || after_key_) throw std::logic_error("JSON: document not closed");
  return out_ + "\n";
}

}  // namespace rockcreep::coupling
