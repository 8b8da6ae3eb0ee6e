// Declarative key tables for YAML input (STYLE.md item 3).
//
// A table lists every key of one YAML mapping once: dotted path, kind, dimension, range, default, a
// one-line doc and a binding to the C++ field it fills. The generic reader walks a YAML mapping against a
// table: unknown keys (with the nearest valid key suggested), wrong types, missing required keys and
// out-of-range values are errors naming file, line and key path. The same table writes the resolved
// values back (every default filled in, SI with units) and prints itself as documentation.
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "coupling/units.h"

namespace rockcreep::coupling {

// A bad input file. what() is the one line "<file>:<line>: <key.path>: <message>".
class CaseError : public std::runtime_error {
 public:
  CaseError(std::string file, int line, std::string key, std::string message);
  const std::string &file() const { return file_; }
  int line() const { return line_; }
  const std::string &key() const { return key_; }
  const std::string &message() const { return message_; }

 private:
  std::string file_;
  int line_;
  std::string key_, message_;
};

// A bad value, thrown without location by value parsers and bindings; the reader adds file, line, key.
struct ValueError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class ValueKind {
  Quantity,  // number with a unit of the key's Dimension (a plain number for Dimensionless)
  Integer,
  Boolean,
  Choice,  // one of a list of names
  Text,
  Path,    // file path, resolved relative to the file it appears in
  Section  // a value the caller reads itself (documented here, skipped by the generic reader)
};

// Allowed values of a number (SI for quantities).
struct Range {
  double lo = -HUGE_VAL, hi = HUGE_VAL;
  bool lo_open = false, hi_open = false;

  static Range any() { return {}; }
  static Range positive() { return {0, HUGE_VAL, true, false}; }
  static Range at_least(double lo) { return {lo, HUGE_VAL, false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open(double lo, double hi) { return {lo, hi, true, true}; }
  static Range left_open(double lo, double hi) { return {lo, hi, true, false}; }   // (lo, hi]
  static Range right_open(double lo, double hi) { return {lo, hi, false, true}; }  // [lo, hi)

  bool contains(double x) const;
  // "> 0 m", ">= 1", "in (0, 1]"; "any" when unbounded.
  std::string describe(Dimension d) const;
};

// What a key is when the file does not give it.
struct Default {
  enum class Mode {
    Required,  // must be given
    Engine,    // keeps the engine struct's own default (read back for the resolved file)
    Text,      // parsed from `text` exactly as if the file said it
    None       // optional, no value (e.g. a packing file)
  };
  Mode mode = Mode::Engine;
  std::string text;

  Default(Mode m = Mode::Engine) : mode(m) {}
  Default(const char *t) : mode(Mode::Text), text(t) {}
};
inline const Default kRequired{Default::Mode::Required};
inline const Default kEngine{Default::Mode::Engine};
inline const Default kNone{Default::Mode::None};

// A parsed value. Which member is meaningful depends on the key's kind.
struct Value {
  double number = 0;         // Quantity (SI)
  std::int64_t integer = 0;  // Integer; Choice: index into choices
  bool boolean = false;
  std::string text;                    // Text; Choice: the name; Path: the resolved path
  std::optional<double> ucs_fraction;  // StressOrUcs given as "<x> UCS"
};

// How a key reaches its C++ field(s). get() returns nothing when the field holds no value (an infinite
// duration, an absent file).
template <class T>
struct Binding {
  std::function<void(T &, const Value &)> set;
  std::function<std::optional<Value>(const T &)> get;
  // What the bound field can hold, for an integer key (field() sets it from the field's type): the key's
  // range is cut to it, so that a value is refused rather than wrapped.
  double lo = -HUGE_VAL, hi = HUGE_VAL;
};

// Everything about a key but its binding.
struct KeySpec {
  std::string path;  // dotted, relative to the table's mapping: "specimen.diameter"
  ValueKind kind = ValueKind::Quantity;
  Dimension dimension = Dimension::Dimensionless;
  Range range;
  std::vector<std::string> choices;
  Default fallback;
  std::string doc;
};

template <class T>
struct Key : KeySpec {
  Binding<T> bind;
};

// Where a key's value was given.
struct Place {
  std::string file;
  int line = 1;
};

// Where a mapping comes from: file name as shown in errors, key-path prefix ("protocol[2].ramp"),
// folder that relative paths are resolved against, and what UCS fractions refer to.
struct ReadContext {
  std::string file;
  std::string prefix;
  std::string base_dir;
  std::optional<double> reference_ucs;
  // Receives "<full.key.path>" -> text as written, for every value given as a UCS fraction.
  std::map<std::string, std::string> *notes = nullptr;
  // Receives "<full.key.path>" -> the file and line of its value, for every key given.
  std::map<std::string, Place> *places = nullptr;
};

int line_of(const YAML::Node &node);  // 1-based; 1 when the node has no mark
std::string join_key(const std::string &prefix, const std::string &key);
// Nearest of `candidates` to `word` (optimal string alignment distance), or "" if none is close.
std::string nearest(const std::string &word, const std::vector<std::string> &candidates);

// One given (or defaulted) key after the generic walk.
struct ParsedKey {
  std::size_t index;  // into the table
  Value value;
  int line;
};

// The generic walk (non-template part of Table<T>::read): checks every key in `node` against `specs`,
// parses each value, applies Default::Text defaults; throws CaseError. Keys with Default::Engine that
// were not given are listed in `engine_defaults`.
std::vector<ParsedKey> read_mapping(const YAML::Node &node, const std::vector<const KeySpec *> &specs,
                                    const ReadContext &ctx, std::vector<std::size_t> &engine_defaults);

// Parses one scalar `node` for `spec` (a list item, say, that no mapping names); throws CaseError naming
// ctx.file, the node's line and `key`.
Value read_scalar(const YAML::Node &node, const KeySpec &spec, const ReadContext &ctx,
                  const std::string &key);

// The value of one key as resolved text ("0.05 m", "true", "power").
std::string format_value(const KeySpec &spec, const Value &v);

// Emits `entries` (dotted path -> writer) as nested YAML mappings, in order. Sections of one parent
// must be contiguous.
void emit_nested(YAML::Emitter &out,
                 const std::vector<std::pair<std::string, std::function<void(YAML::Emitter &)>>> &entries);

// One row of the documentation table.
struct KeyDoc {
  std::string path, type, range, fallback, doc;
};
std::string describe_type(const KeySpec &spec);
void print_key_docs(std::ostream &os, const std::string &title, const std::vector<KeyDoc> &rows);

// ---- Field bindings ----------------------------------------------------------------------------

namespace detail {
template <class F>
F from_value(const Value &v) {
  if constexpr (std::is_same_v<F, double>) {
    return v.number;
  } else if constexpr (std::is_same_v<F, bool>) {
    return v.boolean;
  } else if constexpr (std::is_enum_v<F> || std::is_integral_v<F>) {
    return static_cast<F>(v.integer);
  } else {
    return v.text;
  }
}
template <class F>
std::optional<Value> to_value(const F &f) {
  Value v;
  if constexpr (std::is_same_v<F, double>) {
    if (!std::isfinite(f)) return std::nullopt;
    v.number = f;
  } else if constexpr (std::is_same_v<F, bool>) {
    v.boolean = f;
  } else if constexpr (std::is_enum_v<F> || std::is_integral_v<F>) {
    v.integer = static_cast<std::int64_t>(f);
  } else {
    if (f.empty()) return std::nullopt;
    v.text = f;
  }
  return v;
}
template <class O, class... M>
auto &member(O &object, M... members) {
  return (object.*....*members);
}
}  // namespace detail

// field(&Case::dem, &dem::Config::material, &dem::Material::friction): binds a key to a (nested) member.
template <class C, class F, class... M>
Binding<C> field(F C::*first, M... rest) {
  Binding<C> b;
  b.set = [=](C &c, const Value &v) {
    auto &f = detail::member(c.*first, rest...);
    f = detail::from_value<std::decay_t<decltype(f)>>(v);
  };
  b.get = [=](const C &c) -> std::optional<Value> {
    return detail::to_value(detail::member(c.*first, rest...));
  };
  using Field = std::decay_t<decltype(detail::member(std::declval<C &>().*first, rest...))>;
  if constexpr (std::is_integral_v<Field> && !std::is_same_v<Field, bool>) {
    b.lo = static_cast<double>(std::numeric_limits<Field>::min());
    b.hi = static_cast<double>(std::numeric_limits<Field>::max());
  }
  return b;
}

// Sets both; reads the first.
template <class T>
Binding<T> operator+(Binding<T> a, Binding<T> b) {
  Binding<T> both;
  both.set = [a, b](T &t, const Value &v) {
    a.set(t, v);
    b.set(t, v);
  };
  both.get = a.get;
  both.lo = std::max(a.lo, b.lo), both.hi = std::min(a.hi, b.hi);
  return both;
}

// ---- Key builders (one table line each) ----------------------------------------------------------

template <class T>
Key<T> quantity(std::string path, Dimension d, Range r, Default def, std::string doc, Binding<T> bind) {
  Key<T> k;
  k.path = std::move(path), k.kind = ValueKind::Quantity, k.dimension = d, k.range = r;
  k.fallback = std::move(def), k.doc = std::move(doc), k.bind = std::move(bind);
  return k;
}
template <class T>
Key<T> number(std::string path, Range r, Default def, std::string doc, Binding<T> bind) {
  return quantity(std::move(path), Dimension::Dimensionless, r, std::move(def), std::move(doc),
                  std::move(bind));
}
template <class T>
Key<T> integer(std::string path, Range r, Default def, std::string doc, Binding<T> bind) {
  Key<T> k =
      quantity(std::move(path), Dimension::Dimensionless, r, std::move(def), std::move(doc), std::move(bind));
  k.kind = ValueKind::Integer;
  // No more than the field holds (an int: 2^31 - 1), so that 2^32 + 1 is refused rather than read as 1.
  // A 64-bit field holds whatever the parser reads.
  constexpr double kExact = 9007199254740992.0;  // 2^53
  if (k.bind.lo > k.range.lo && k.bind.lo > -kExact) k.range.lo = k.bind.lo, k.range.lo_open = false;
  if (k.bind.hi < k.range.hi && k.bind.hi < kExact) k.range.hi = k.bind.hi, k.range.hi_open = false;
  return k;
}
template <class T>
Key<T> boolean(std::string path, Default def, std::string doc, Binding<T> bind) {
  Key<T> k = quantity(std::move(path), Dimension::Dimensionless, Range::any(), std::move(def), std::move(doc),
                      std::move(bind));
  k.kind = ValueKind::Boolean;
  return k;
}
template <class T>
Key<T> choice(std::string path, std::vector<std::string> choices, Default def, std::string doc,
              Binding<T> bind) {
  Key<T> k = quantity(std::move(path), Dimension::Dimensionless, Range::any(), std::move(def), std::move(doc),
                      std::move(bind));
  k.kind = ValueKind::Choice;
  k.choices = std::move(choices);
  return k;
}
template <class T>
Key<T> text(std::string path, Default def, std::string doc, Binding<T> bind) {
  Key<T> k = quantity(std::move(path), Dimension::Dimensionless, Range::any(), std::move(def), std::move(doc),
                      std::move(bind));
  k.kind = ValueKind::Text;
  return k;
}
template <class T>
Key<T> file_path(std::string path, Default def, std::string doc, Binding<T> bind) {
  Key<T> k = text(std::move(path), std::move(def), std::move(doc), std::move(bind));
  k.kind = ValueKind::Path;
  return k;
}
// A key whose value the caller reads itself; `type` is how the docs describe it.
template <class T>
Key<T> section(std::string path, std::string type, Default def, std::string doc) {
  Key<T> k;
  k.path = std::move(path), k.kind = ValueKind::Section, k.fallback = std::move(def);
  k.doc = std::move(doc);
  k.choices = {std::move(type)};
  return k;
}

// ---- A table of keys for one mapping ---------------------------------------------------------------

template <class T>
class Table {
 public:
  Table(std::string title, std::vector<Key<T>> keys) : title_(std::move(title)), keys_(std::move(keys)) {
    for (const Key<T> &k : keys_) specs_.push_back(&k);
  }
  Table(const Table &) = delete;
  Table &operator=(const Table &) = delete;

  const std::string &title() const { return title_; }
  const std::vector<Key<T>> &keys() const { return keys_; }
  const std::vector<const KeySpec *> &specs() const { return specs_; }

  // Reads mapping `node` into `target`. Section keys are left to the caller.
  void read(const YAML::Node &node, const ReadContext &ctx, T &target) const {
    std::vector<std::size_t> engine_defaults;
    for (const ParsedKey &p : read_mapping(node, specs_, ctx, engine_defaults)) {
      const Key<T> &k = keys_[p.index];
      try {
        k.bind.set(target, p.value);
      } catch (const ValueError &e) {
        throw CaseError(ctx.file, p.line, join_key(ctx.prefix, k.path), e.what());
      }
    }
    // A key bound to several fields keeps them equal even when it takes the engine default.
    for (std::size_t i : engine_defaults) {
      if (auto v = keys_[i].bind.get(target)) keys_[i].bind.set(target, *v);
    }
  }

  // Emits every key with a value, nested by path. `section_writer` emits the Section keys' values.
  void write(YAML::Emitter &out, const T &target, const std::string &prefix,
             const std::map<std::string, std::string> &notes,
             const std::function<void(const std::string &, YAML::Emitter &)> &section_writer = {}) const {
    std::vector<std::pair<std::string, std::function<void(YAML::Emitter &)>>> entries;
    for (const Key<T> &k : keys_) {
      if (k.kind == ValueKind::Section) {
        if (section_writer) entries.push_back({k.path, [&](YAML::Emitter &e) { section_writer(k.path, e); }});
        continue;
      }
      std::optional<Value> v = k.bind.get(target);
      if (!v) continue;
      std::string text = format_value(k, *v);
      auto note = notes.find(join_key(prefix, k.path));
      std::string comment = note == notes.end() ? std::string() : note->second;
      entries.push_back({k.path, [text, comment](YAML::Emitter &e) {
                           e << text;
                           if (!comment.empty()) e << YAML::Comment(comment);
                         }});
    }
    emit_nested(out, entries);
  }

  // Documentation rows; engine defaults are read from `defaults` (a default-constructed target).
  std::vector<KeyDoc> docs(const T &defaults, const std::string &prefix = "") const {
    std::vector<KeyDoc> rows;
    for (const Key<T> &k : keys_) {
      KeyDoc row{join_key(prefix, k.path), describe_type(k), "", "", k.doc};
      if (k.kind == ValueKind::Quantity || k.kind == ValueKind::Integer)
        row.range = k.range.describe(k.dimension);
      switch (k.fallback.mode) {
        case Default::Mode::Required:
          row.fallback = "required";
          break;
        case Default::Mode::None:
          row.fallback = "none";
          break;
        case Default::Mode::Text:
          row.fallback = k.fallback.text;
          break;
        case Default::Mode::Engine:
          if (k.kind == ValueKind::Section) break;
          if (auto v = k.bind.get(defaults)) row.fallback = format_value(k, *v);
          break;
      }
      rows.push_back(row);
    }
    return rows;
  }

 private:
  std::string title_;
  std::vector<Key<T>> keys_;
  std::vector<const KeySpec *> specs_;
};

}  // namespace rockcreep::coupling
