#include "coupling/schema.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <set>

namespace rockcreep::coupling {

CaseError::CaseError(std::string file, int line, std::string key, std::string message)
    : std::runtime_error(file + ":" + std::to_string(line) + ": " + key + ": " + message),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      message_(std::move(message)) {}

bool Range::contains(double x) const {
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  if (hi_open ? !(x < hi) : !(x <= hi)) return false;
  return true;
}

std::string Range::describe(Dimension d) const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  const std::string unit = d == Dimension::Dimensionless ? "" : std::string(" ") + si_unit(d);
  if (!has_lo && !has_hi) return "any";
  if (has_lo && !has_hi) return (lo_open ? "> " : ">= ") + format_number(lo) + unit;
  if (!has_lo) return (hi_open ? "< " : "<= ") + format_number(hi) + unit;
  return std::string("in ") + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) +
         (hi_open ? ")" : "]") + unit;
}

int line_of(const YAML::Node &node) {
  const YAML::Mark m = node.Mark();
  return m.line >= 0 ? m.line + 1 : 1;
}

std::string join_key(const std::string &prefix, const std::string &key) {
  if (prefix.empty()) return key;
  if (key.empty()) return prefix;
  return prefix + "." + key;
}

namespace {

std::string lower(std::string s) {
  for (char &c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Optimal string alignment distance: insertions, deletions, substitutions, adjacent transpositions.
std::size_t osa_distance(const std::string &a, const std::string &b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

const char *node_kind(const YAML::Node &n) {
  if (n.IsMap()) return "a mapping";
  if (n.IsSequence()) return "a list";
  if (n.IsNull()) return "nothing";
  return "a scalar";
}

std::string join(const std::vector<std::string> &items, const char *sep = ", ") {
  std::string out;
  for (const std::string &s : items) {
    if (!out.empty()) out += sep;
    out += s;
  }
  return out;
}

// The names directly below `rel_prefix` ("" or "specimen.") among the specs' paths, in table order.
std::vector<std::string> children(const std::vector<const KeySpec *> &specs, const std::string &rel_prefix) {
  std::vector<std::string> out;
  for (const KeySpec *s : specs) {
    if (s->path.compare(0, rel_prefix.size(), rel_prefix) != 0) continue;
    std::string rest = s->path.substr(rel_prefix.size());
    std::string head = rest.substr(0, rest.find('.'));
    if (std::find(out.begin(), out.end(), head) == out.end()) out.push_back(head);
  }
  return out;
}

bool is_section(const std::vector<const KeySpec *> &specs, const std::string &rel) {
  for (const KeySpec *s : specs) {
    if (s->path.size() > rel.size() && s->path.compare(0, rel.size(), rel) == 0 &&
        s->path[rel.size()] == '.') {
      return true;
    }
  }
  return false;
}

bool parse_integer(const std::string &text, std::int64_t &out) {
  std::size_t i = 0;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
  if (i == text.size()) return false;
  for (std::size_t j = i; j < text.size(); ++j) {
    if (!std::isdigit(static_cast<unsigned char>(text[j]))) return false;
  }
  errno = 0;
  long long v = std::strtoll(text.c_str(), nullptr, 10);
  if (errno == ERANGE) return false;
  out = v;
  return true;
}

// Parses the text of one scalar for `spec`; throws ValueError (no location) on a bad value.
Value parse_text(const KeySpec &spec, const std::string &raw, const ReadContext &ctx) {
  Value v;
  std::string text = raw;
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.erase(text.begin());
  switch (spec.kind) {
    case ValueKind::Quantity: {
      try {
        Quantity q = parse_quantity(text, spec.dimension, ctx.reference_ucs);
        v.number = q.value;
        v.ucs_fraction = q.ucs_fraction;
      } catch (const UnitError &e) {
        throw ValueError(e.what());
      }
      if (!std::isfinite(v.number))  // 1e300 GPa: finite as written, not in SI
        throw ValueError("'" + text + "' is not a finite number in SI units (" + (v.number > 0 ? "+" : "-") +
                         "inf after the unit conversion)");
      if (!spec.range.contains(v.number)) {
        throw ValueError("'" + text + "' is out of range: must be " + spec.range.describe(spec.dimension));
      }
      break;
    }
    case ValueKind::Integer:
      if (!parse_integer(text, v.integer)) throw ValueError("expected an integer, got '" + text + "'");
      if (!spec.range.contains(static_cast<double>(v.integer))) {
        throw ValueError(text + " is out of range: must be " + spec.range.describe(Dimension::Dimensionless));
      }
      break;
    case ValueKind::Boolean: {
      const std::string t = lower(text);
      if (t == "true" || t == "yes" || t == "on") {
        v.boolean = true;
      } else if (t == "false" || t == "no" || t == "off") {
        v.boolean = false;
      } else {
        throw ValueError("expected true or false, got '" + text + "'");
      }
      break;
    }
    case ValueKind::Choice: {
      auto it = std::find(spec.choices.begin(), spec.choices.end(), text);
      if (it == spec.choices.end()) {
        std::string near = nearest(text, spec.choices);
        throw ValueError("'" + text + "' is not allowed" +
                         (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                         "; one of: " + join(spec.choices));
      }
      v.integer = it - spec.choices.begin();
      v.text = text;
      break;
    }
    case ValueKind::Text:
      v.text = text;
      break;
    case ValueKind::Path: {
      if (text.empty()) throw ValueError("expected a file path, got an empty string");
      std::filesystem::path p(text);
      if (p.is_relative() && !ctx.base_dir.empty()) p = std::filesystem::path(ctx.base_dir) / p;
      v.text = p.lexically_normal().string();
      break;
    }
    case ValueKind::Section:
      break;
  }
  return v;
}

}  // namespace

std::string nearest(const std::string &word, const std::vector<std::string> &candidates) {
  const std::string w = lower(word);
  const std::size_t limit = w.size() <= 3 ? 1 : (w.size() <= 8 ? 2 : 3);
  std::string best;
  std::size_t best_d = limit + 1;
  for (const std::string &c : candidates) {
    const std::size_t d = osa_distance(w, lower(c));
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

std::vector<ParsedKey> read_mapping(const YAML::Node &node, const std::vector<const KeySpec *> &specs,
                                    const ReadContext &ctx, std::vector<std::size_t> &engine_defaults) {
  std::vector<bool> given(specs.size(), false);
  std::vector<ParsedKey> out;
  std::map<std::string, int> section_lines;  // relative section path -> line of its mapping
  section_lines[""] = line_of(node);
  const std::string where = ctx.prefix.empty() ? "(document)" : ctx.prefix;
  if (!node.IsNull() && !node.IsMap()) {
    throw CaseError(ctx.file, line_of(node), where,
                    std::string("expected a mapping with keys ") + join(children(specs, "")) + ", got " +
                        node_kind(node));
  }

  std::function<void(const YAML::Node &, const std::string &)> walk = [&](const YAML::Node &map,
                                                                          const std::string &rel_prefix) {
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const YAML::Node key_node = it->first;
      const YAML::Node value = it->second;
      const int key_line = line_of(key_node);
      if (!key_node.IsScalar()) {
        throw CaseError(ctx.file, key_line, join_key(ctx.prefix, rel_prefix + "?"),
                        "a key must be a plain name, got " + std::string(node_kind(key_node)));
      }
      const std::string name = key_node.Scalar();
      const std::string rel = rel_prefix + name;
      const std::string full = join_key(ctx.prefix, rel);
      if (!seen.insert(name).second) throw CaseError(ctx.file, key_line, full, "duplicate key");

      auto spec_it =
          std::find_if(specs.begin(), specs.end(), [&](const KeySpec *s) { return s->path == rel; });
      if (spec_it != specs.end()) {
        const std::size_t index = spec_it - specs.begin();
        const KeySpec &spec = **spec_it;
        given[index] = true;
        if (spec.kind == ValueKind::Section) continue;
        // An empty value's node is marked at the token after it (the next line): name the key's line.
        const int value_line = value.IsNull() || value.Mark().line < 0 ? key_line : line_of(value);
        if (ctx.places) (*ctx.places)[full] = {ctx.file, value_line};
        if (!value.IsScalar()) {
          throw CaseError(
              ctx.file, value_line, full,
              (value.IsNull() ? std::string("has no value") : std::string("got ") + node_kind(value)) +
                  "; expected " + describe_type(spec));
        }
        try {
          Value v = parse_text(spec, value.Scalar(), ctx);
          if (v.ucs_fraction && ctx.notes) (*ctx.notes)[full] = value.Scalar();
          out.push_back({index, std::move(v), value_line});
        } catch (const ValueError &e) {
          throw CaseError(ctx.file, value_line, full, e.what());
        }
        continue;
      }
      if (is_section(specs, rel)) {
        section_lines[rel] = value.IsNull() || value.Mark().line < 0 ? key_line : line_of(value);
        if (value.IsMap()) {
          walk(value, rel + ".");
        } else if (!value.IsNull()) {
          throw CaseError(ctx.file, key_line, full,
                          "expected a mapping with keys " + join(children(specs, rel + ".")) + ", got " +
                              node_kind(value));
        }
        continue;
      }
      // Unknown: suggest a sibling, or the same name elsewhere in the table.
      const std::vector<std::string> siblings = children(specs, rel_prefix);
      std::string hint;
      std::string near = nearest(name, siblings);
      if (!near.empty()) {
        hint = " (did you mean '" + near + "'?)";
      } else {
        for (const KeySpec *s : specs) {
          const std::string leaf =
              s->path.substr(s->path.rfind('.') == std::string::npos ? 0 : s->path.rfind('.') + 1);
          if (leaf == name) hint = " (did you mean '" + join_key(ctx.prefix, s->path) + "'?)";
        }
      }
      throw CaseError(ctx.file, key_line, full,
                      "unknown key '" + name + "'" + hint + "; allowed here: " + join(siblings));
    }
  };
  if (node.IsMap()) walk(node, "");

  for (std::size_t i = 0; i < specs.size(); ++i) {
    if (given[i]) continue;
    const KeySpec &spec = *specs[i];
    // The line of the innermost mapping that exists on the way to this key.
    int line = section_lines[""];
    for (std::string rel = spec.path; rel.find('.') != std::string::npos;) {
      rel = rel.substr(0, rel.rfind('.'));
      auto s = section_lines.find(rel);
      if (s != section_lines.end()) {
        line = s->second;
        break;
      }
    }
    switch (spec.fallback.mode) {
      case Default::Mode::Required:
        throw CaseError(ctx.file, line, join_key(ctx.prefix, spec.path),
                        "is required but missing; expected " + describe_type(spec));
      case Default::Mode::Text:
        if (spec.kind == ValueKind::Section) break;  // the caller reads a section and applies its default
        try {
          out.push_back({i, parse_text(spec, spec.fallback.text, ctx), line});
        } catch (const ValueError &e) {
          throw std::logic_error("bad default of " + spec.path + ": " + e.what());
        }
        break;
      case Default::Mode::Engine:
        if (spec.kind != ValueKind::Section) engine_defaults.push_back(i);
        break;
      case Default::Mode::None:
        break;
    }
  }
  return out;
}

Value read_scalar(const YAML::Node &node, const KeySpec &spec, const ReadContext &ctx,
                  const std::string &key) {
  if (!node.IsScalar()) {
    throw CaseError(ctx.file, line_of(node), key,
                    (node.IsNull() ? std::string("has no value") : std::string("got ") + node_kind(node)) +
                        "; expected " + describe_type(spec));
  }
  try {
    return parse_text(spec, node.Scalar(), ctx);
  } catch (const ValueError &e) {
    throw CaseError(ctx.file, line_of(node), key, e.what());
  }
}

std::string format_value(const KeySpec &spec, const Value &v) {
  switch (spec.kind) {
    case ValueKind::Quantity:
      return format_quantity(v.number, spec.dimension);
    case ValueKind::Integer:
      return std::to_string(v.integer);
    case ValueKind::Boolean:
      return v.boolean ? "true" : "false";
    case ValueKind::Choice:
      if (!v.text.empty()) return v.text;
      return spec.choices.at(static_cast<std::size_t>(v.integer));
    case ValueKind::Text:
    case ValueKind::Path:
      return v.text;
    case ValueKind::Section:
      return "";
  }
  return "";
}

void emit_nested(YAML::Emitter &out,
                 const std::vector<std::pair<std::string, std::function<void(YAML::Emitter &)>>> &entries) {
  std::vector<std::string> open;
  for (const auto &[path, writer] : entries) {
    std::vector<std::string> parts;
    for (std::size_t b = 0;;) {
      std::size_t e = path.find('.', b);
      parts.push_back(path.substr(b, e == std::string::npos ? std::string::npos : e - b));
      if (e == std::string::npos) break;
      b = e + 1;
    }
    const std::string leaf = parts.back();
    parts.pop_back();
    std::size_t common = 0;
    while (common < open.size() && common < parts.size() && open[common] == parts[common]) ++common;
    while (open.size() > common) {
      out << YAML::EndMap;
      open.pop_back();
    }
    for (std::size_t i = common; i < parts.size(); ++i) {
      out << YAML::Key << parts[i] << YAML::Value << YAML::BeginMap;
      open.push_back(parts[i]);
    }
    out << YAML::Key << leaf << YAML::Value;
    writer(out);
  }
  while (!open.empty()) {
    out << YAML::EndMap;
    open.pop_back();
  }
}

std::string describe_type(const KeySpec &spec) {
  switch (spec.kind) {
    case ValueKind::Quantity:
      if (spec.dimension == Dimension::Dimensionless) return "a plain number";
      if (spec.dimension == Dimension::StressOrUcs) {
        return "a stress (Pa, kPa, MPa, GPa) or a fraction of reference_ucs ('0.7 UCS')";
      }
      return std::string("a ") + dimension_name(spec.dimension) + " (" + allowed_units(spec.dimension) + ")";
    case ValueKind::Integer:
      return "an integer";
    case ValueKind::Boolean:
      return "true or false";
    case ValueKind::Choice:
      return "one of: " + join(spec.choices);
    case ValueKind::Text:
      return "text";
    case ValueKind::Path:
      return "a file path";
    case ValueKind::Section:
      return spec.choices.empty() ? "a mapping" : spec.choices.front();
  }
  return "";
}

void print_key_docs(std::ostream &os, const std::string &title, const std::vector<KeyDoc> &rows) {
  os << "## " << title << "\n\n| key | type | range | default | description |\n|---|---|---|---|---|\n";
  for (const KeyDoc &r : rows) {
    os << "| `" << r.path << "` | " << r.type << " | " << r.range << " | " << r.fallback << " | " << r.doc
       << " |\n";
  }
  os << "\n";
}

}  // namespace rockcreep::coupling
