#include "coupling/study.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <set>

namespace rockcreep::coupling {

namespace {

namespace fs = std::filesystem;

// ---- The key tables --------------------------------------------------------------------------------

struct StudyHead {
  std::string name, ucs_case, quick;
};
struct EntryHead {
  std::string name;
};

// clang-format off
const Table<StudyHead> &study_table() {
  static const Table<StudyHead> t("Study file", {
    text<StudyHead>("name", kEngine, "study name (default: the study file's name without extension)", field(&StudyHead::name)),
    section<StudyHead>("base", "a case file's path, or an inline case mapping", kRequired, "the case every entry starts from; a path is relative to the study file"),
    text<StudyHead>("ucs_case", kNone, "the entry (by its `name` as written) whose UCS result (summary.json `ucs_pa`) sets `ucs` of every other case that gives stresses as '0.7 UCS'; its cases run first", field(&StudyHead::ucs_case)),
    section<StudyHead>("seeds", "a list of integers >= 0", kNone, "packing seeds of every entry that gives no `seeds` (default: the base case's seed)"),
    file_path<StudyHead>("quick", kNone, "the study that `rockcreep study --quick` runs instead of this one (small specimen, few cases); relative to the study file", field(&StudyHead::quick)),
    section<StudyHead>("cases", "a list of entries", kRequired, "each entry is one case, or a family of cases (see Study entry)"),
  });
  return t;
}

const Table<EntryHead> &entry_table() {
  static const Table<EntryHead> t("Study entry (an item of `cases`)", {
    text<EntryHead>("name", kRequired, "case name; {v} is variable v's value as written without its unit, {v%} 100 x its number; `_s<seed>` is appended when the entry has several seeds", field(&EntryHead::name)),
    section<EntryHead>("vary", "a mapping of variable -> list of values", kNone, "one case per value; several variables: every combination, the last varying fastest"),
    section<EntryHead>("rows", "a list of mappings variable -> value", kNone, "one case per row (every row gives the same variables); combined with `vary`"),
    section<EntryHead>("set", "a mapping of dotted case keys -> values", kNone, "overrides of the base case: `material.psc.beta1: 5e-15 m/s`, `specimen.diameter: 20 mm`, `material: other.yaml`"),
    section<EntryHead>("protocol", "a list of stages", kNone, "replaces the base case's protocol (case file syntax)"),
    section<EntryHead>("seeds", "a list of integers >= 0", kNone, "packing seeds: one case per seed (default: the study's `seeds`)"),
  });
  return t;
}
// clang-format on

// The spec a seed is read with.
const KeySpec &seed_spec() {
  static const Key<EntryHead> k = integer<EntryHead>("seed", Range::at_least(0), kRequired, "", {});
  return k;
}

std::string join(const std::vector<std::string> &items) {
  std::string out;
  for (const std::string &s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

bool is_variable_name(const std::string &s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

bool is_folder_name(const std::string &s) {
  if (s.empty() || s == "." || s == ".." || s == "cases") return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

std::vector<std::string> split_dots(const std::string &path) {
  std::vector<std::string> parts;
  for (std::size_t b = 0;;) {
    const std::size_t e = path.find('.', b);
    parts.push_back(path.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return parts;
}

// A child of a mapping, without creating it (yaml-cpp's non-const operator[] may).
YAML::Node child(const YAML::Node &map, const std::string &key) {
  const YAML::Node &m = map;
  if (!m.IsDefined() || !m.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node value = m[key];
  return value.IsDefined() ? value : YAML::Node(YAML::NodeType::Undefined);
}

// Sets map[a][b]...[z] = value along a dotted path, making the mappings on the way.
void set_path(YAML::Node root, const std::vector<std::string> &path, const YAML::Node &value) {
  YAML::Node cur;
  cur.reset(root);
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    if (!child(cur, path[i]).IsMap()) cur[path[i]] = YAML::Node(YAML::NodeType::Map);
    YAML::Node next;
    next.reset(cur[path[i]]);
    cur.reset(next);
  }
  cur[path.back()] = value;
}

std::vector<std::uint64_t> read_seeds(const YAML::Node &node, const ReadContext &ctx, const std::string &key,
                                      int key_line) {
  if (!node.IsSequence() || node.size() == 0) {
    throw CaseError(ctx.file, node.IsNull() ? key_line : line_of(node), key,
                    "expected a non-empty list of integers >= 0, e.g. [1, 2, 3]");
  }
  std::vector<std::uint64_t> seeds;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string where = key + "[" + std::to_string(i) + "]";
    const Value v = read_scalar(node[i], seed_spec(), ctx, where);
    const auto seed = static_cast<std::uint64_t>(v.integer);
    if (std::find(seeds.begin(), seeds.end(), seed) != seeds.end())
      throw CaseError(ctx.file, line_of(node[i]), where, "seed " + std::to_string(seed) + " is listed twice");
    seeds.push_back(seed);
  }
  return seeds;
}

// One entry's variables, checked.
struct Variables {
  std::vector<std::string> row_names;                     // the variables of `rows`, in the first row's order
  std::size_t rows = 0;                                   // 0: no `rows`
  std::vector<std::pair<std::string, std::size_t>> vary;  // variable, number of values
};

Variables read_variables(const YAML::Node &entry, const ReadContext &ctx) {
  Variables v;
  std::set<std::string> names;
  auto declare = [&](const YAML::Node &key, const std::string &where) {
    const std::string name = key.Scalar();
    if (!is_variable_name(name))
      throw CaseError(ctx.file, line_of(key), where,
                      "'" + name + "' is not a variable name: a letter or '_', then letters, digits, '_'");
    return name;
  };
  const YAML::Node rows = child(entry, "rows");
  if (rows.IsDefined()) {
    const std::string where = join_key(ctx.prefix, "rows");
    if (!rows.IsSequence() || rows.size() == 0)
      throw CaseError(
          ctx.file, line_of(rows), where,
          "expected a non-empty list of mappings variable -> value, e.g. [{scheme: 1, beta2: 15}]");
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const YAML::Node row = rows[r];
      const std::string rw = where + "[" + std::to_string(r) + "]";
      if (!row.IsMap() || row.size() == 0)
        throw CaseError(ctx.file, line_of(row), rw, "expected a mapping variable -> value");
      std::vector<std::string> keys;
      for (auto it = row.begin(); it != row.end(); ++it) {
        const std::string name = declare(it->first, rw);
        if (!it->second.IsScalar())
          throw CaseError(ctx.file, line_of(it->second), rw + "." + name, "expected one value (a scalar)");
        keys.push_back(name);
      }
      if (r == 0) {
        v.row_names = keys;
      } else {
        std::vector<std::string> a = keys, b = v.row_names;
        std::sort(a.begin(), a.end());
        std::sort(b.begin(), b.end());
        if (a != b)
          throw CaseError(
              ctx.file, line_of(row), rw,
              "gives " + join(keys) + "; every row gives the first row's variables: " + join(v.row_names));
      }
    }
    v.rows = rows.size();
    names.insert(v.row_names.begin(), v.row_names.end());
  }
  const YAML::Node vary = child(entry, "vary");
  if (vary.IsDefined()) {
    const std::string where = join_key(ctx.prefix, "vary");
    if (!vary.IsMap() || vary.size() == 0)
      throw CaseError(ctx.file, line_of(vary), where,
                      "expected a mapping variable -> list of values, e.g. {p: [5 MPa, 10 MPa]}");
    for (auto it = vary.begin(); it != vary.end(); ++it) {
      const std::string name = declare(it->first, where);
      const std::string vw = where + "." + name;
      if (!names.insert(name).second)
        throw CaseError(ctx.file, line_of(it->first), vw, "variable '" + name + "' is given twice");
      const YAML::Node values = it->second;
      if (!values.IsSequence() || values.size() == 0)
        throw CaseError(ctx.file, line_of(values.IsNull() ? it->first : values), vw,
                        "expected a non-empty list of values, e.g. [5 MPa, 10 MPa]");
      for (std::size_t i = 0; i < values.size(); ++i) {
        if (!values[i].IsScalar())
          throw CaseError(ctx.file, line_of(values[i]), vw + "[" + std::to_string(i) + "]",
                          "expected one value (a scalar)");
      }
      v.vary.push_back({name, values.size()});
    }
  }
  return v;
}

// The `set` keys of an entry, checked against the case keys.
std::vector<std::string> read_set_keys(const YAML::Node &entry, const ReadContext &ctx, bool seeds_given) {
  std::vector<std::string> keys;
  const YAML::Node set = child(entry, "set");
  if (!set.IsDefined()) return keys;
  const std::string where = join_key(ctx.prefix, "set");
  if (!set.IsMap())
    throw CaseError(ctx.file, line_of(set), where,
                    "expected a mapping of dotted case keys -> values, e.g. {material.psc.beta1: 5e-15 m/s}");
  static const std::vector<std::string> allowed = case_scalar_keys();
  for (auto it = set.begin(); it != set.end(); ++it) {
    const std::string key = it->first.Scalar();
    const std::string full = where + "." + key;
    if (key == "name" || key == "protocol")
      throw CaseError(
          ctx.file, line_of(it->first), full,
          key == "name" ? "the entry's `name` names its cases" : "give the entry's own `protocol`");
    if (key == "specimen.seed" && seeds_given)
      throw CaseError(ctx.file, line_of(it->first), full,
                      "the seeds come from `seeds`; give one or the other");
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      const std::string near = nearest(key, allowed);
      throw CaseError(
          ctx.file, line_of(it->first), full,
          "unknown case key '" + key + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)") +
              "; `rockcreep case-keys` lists them (dotted: specimen.diameter, material.psc.beta1)");
    }
    if (!it->second.IsScalar())
      throw CaseError(ctx.file, line_of(it->second), full, "expected one value (a scalar)");
    keys.push_back(key);
  }
  return keys;
}

// "{p}" -> the value as written without its unit, "{p%}" -> 100 x its number.
std::string format_name(const std::string &pattern, const std::map<std::string, std::string> &values,
                        const ReadContext &ctx, int line) {
  const std::string key = join_key(ctx.prefix, "name");
  std::string out;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '{') {
      out += pattern[i];
      continue;
    }
    const std::size_t close = pattern.find('}', i);
    if (close == std::string::npos) throw CaseError(ctx.file, line, key, "'{' without a closing '}'");
    std::string var = pattern.substr(i + 1, close - i - 1);
    const bool percent = !var.empty() && var.back() == '%';
    if (percent) var.pop_back();
    auto it = values.find(var);
    if (it == values.end()) {
      std::vector<std::string> names;
      for (const auto &[n, v] : values) names.push_back(n);
      const std::string near = nearest(var, names);
      throw CaseError(ctx.file, line, key,
                      "unknown variable '{" + var + "}'" +
                          (near.empty() ? "" : " (did you mean '{" + near + "}'?)") +
                          "; this entry's variables: " + (names.empty() ? "none" : join(names)));
    }
    std::string label = it->second.substr(0, it->second.find_first_of(" \t"));
    if (percent) {
      char *end = nullptr;
      const double x = std::strtod(label.c_str(), &end);
      if (end == label.c_str())
        throw CaseError(ctx.file, line, key, "{" + var + "%} needs a number, got '" + it->second + "'");
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.6g", 100 * x);
      label = buf;
    }
    out += label;
    i = close;
  }
  return out;
}

// The variables' nodes in a fresh parse of an entry.
std::map<std::string, YAML::Node> variable_nodes(const YAML::Node &entry, const StudyCase &c) {
  std::map<std::string, YAML::Node> nodes;
  for (const auto &[name, index] : c.choice) {
    const YAML::Node row_value = child(entry, "rows").IsDefined() ? child(entry["rows"][index], name)
                                                                  : YAML::Node(YAML::NodeType::Undefined);
    if (row_value.IsDefined()) {
      nodes[name].reset(row_value);
    } else {
      nodes[name].reset(entry["vary"][name][index]);
    }
  }
  return nodes;
}

// Replaces every scalar "$v" below `node` by variable v's node (which keeps its line in the study file).
void substitute(YAML::Node node, const std::map<std::string, YAML::Node> &vars, const ReadContext &ctx,
                const std::string &where) {
  auto replacement = [&](const YAML::Node &n, const std::string &key) -> std::optional<YAML::Node> {
    if (!n.IsScalar()) return std::nullopt;
    const std::string s = n.Scalar();
    const std::size_t dollar = s.find('$');
    if (dollar == std::string::npos) return std::nullopt;
    const std::string name = s.substr(dollar + 1);
    if (dollar != 0 || !is_variable_name(name)) {
      throw CaseError(
          ctx.file, line_of(n), key,
          "'" + s + "': a variable stands alone as the whole value ('$p'), its values carry the units");
    }
    auto it = vars.find(name);
    if (it == vars.end()) {
      std::vector<std::string> names;
      for (const auto &[v, x] : vars) names.push_back(v);
      const std::string near = nearest(name, names);
      throw CaseError(ctx.file, line_of(n), key,
                      "unknown variable '$" + name + "'" +
                          (near.empty() ? "" : " (did you mean '$" + near + "'?)") +
                          "; this entry's variables: " + (names.empty() ? "none" : join(names)));
    }
    return it->second;
  };
  if (node.IsMap()) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.Scalar();
      if (auto r = replacement(it->second, where + "." + key)) {
        node[key] = *r;
      } else {
        substitute(it->second, vars, ctx, where + "." + key);
      }
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string key = where + "[" + std::to_string(i) + "]";
      if (auto r = replacement(node[i], key)) {
        node[i] = *r;
      } else {
        substitute(node[i], vars, ctx, key);
      }
    }
  }
}

// The base case document, fresh; paths in a base case file made absolute so that they mean the same in
// the study's document.
YAML::Node base_document(const Study &s, const YAML::Node &study_root) {
  if (s.base_file.empty()) {
    YAML::Node b;
    b.reset(study_root["base"]);
    return b;
  }
  YAML::Node doc = load_yaml_text(s.base_text, s.base_file.string());
  const fs::path dir = s.base_file.parent_path();
  auto absolute = [&](const YAML::Node &n) {
    const fs::path p(n.Scalar());
    return YAML::Node(fs::absolute(p.is_relative() ? dir / p : p).lexically_normal().string());
  };
  const YAML::Node material = child(doc, "material");
  if (material.IsScalar()) doc["material"] = absolute(material);
  const YAML::Node packing = child(child(doc, "specimen"), "packing");
  if (packing.IsScalar()) doc["specimen"]["packing"] = absolute(packing);
  return doc;
}

// Makes the document's material inline (so that `set` can change its keys), keeping its name.
void inline_material(YAML::Node doc, const fs::path &relative_to, const std::string &file) {
  const YAML::Node material = child(doc, "material");
  if (!material.IsScalar()) return;
  fs::path p(material.Scalar());
  if (p.is_relative()) p = relative_to / p;
  p = p.lexically_normal();
  YAML::Node m =
      load_yaml_text(read_input_file(p, file, line_of(material), "material", "material file"), p.string());
  if (!m.IsMap()) throw CaseError(p.string(), 1, "material", "expected a mapping of material keys");
  if (!child(m, "name").IsDefined()) m["name"] = YAML::Node(p.stem().string());
  doc["material"] = m;
}

struct Built {
  YAML::Node document;
  std::vector<std::string> set_keys;
  bool protocol = false;
};

// The case document of one study case.
Built build_document(const Study &s, const StudyCase &c, const std::optional<double> &ucs) {
  const std::string file = s.file.string();
  YAML::Node root = load_yaml_text(s.text, file);
  YAML::Node entry;
  entry.reset(root["cases"][c.entry]);
  ReadContext ctx;
  ctx.file = file;
  ctx.prefix = "cases[" + std::to_string(c.entry) + "]";
  const auto vars = variable_nodes(entry, c);
  Built b;
  b.document = base_document(s, root);
  YAML::Node &doc = b.document;
  doc["name"] = YAML::Node(c.name);
  const YAML::Node protocol = child(entry, "protocol");
  if (protocol.IsDefined()) {
    substitute(protocol, vars, ctx, ctx.prefix + ".protocol");
    doc["protocol"] = protocol;
    b.protocol = true;
  }
  const YAML::Node set = child(entry, "set");
  if (set.IsMap()) {
    for (auto it = set.begin(); it != set.end(); ++it) {
      const std::string key = it->first.Scalar();
      YAML::Node value;
      value.reset(it->second);
      YAML::Node holder(YAML::NodeType::Map);
      holder["v"] = value;
      substitute(holder, vars, ctx, ctx.prefix + ".set");
      const std::vector<std::string> path = split_dots(key);
      if (path.size() > 1 && path[0] == "material")
        inline_material(doc, s.base_file.empty() ? s.file.parent_path() : s.base_file.parent_path(), file);
      set_path(doc, path, holder["v"]);
      b.set_keys.push_back(key);
    }
  }
  if (c.seed_given) set_path(doc, {"specimen", "seed"}, YAML::Node(std::to_string(c.seed)));
  if (ucs) doc["ucs"] = YAML::Node(format_quantity(*ucs, Dimension::Stress));
  return b;
}

bool starts_with_key(const std::string &key, const std::string &prefix) {
  return key == prefix || (key.size() > prefix.size() && key.compare(0, prefix.size(), prefix) == 0 &&
                           (key[prefix.size()] == '.' || key[prefix.size()] == '['));
}

// Parses a study case; errors name the file the offending value came from, and the study key.
Case parse_study_case(const Study &s, const StudyCase &c, const std::optional<double> &ucs) {
  const Built b = build_document(s, c, ucs);
  try {
    return parse_case_node(b.document, s.file);
  } catch (const CaseError &e) {
    if (e.file() != s.file.string()) throw;  // an error inside a material file names that file
    const std::string entry = "cases[" + std::to_string(c.entry) + "]";
    const std::string msg = e.message() + " (case '" + c.name + "')";
    for (const std::string &k : b.set_keys)
      if (starts_with_key(e.key(), k)) throw CaseError(e.file(), e.line(), entry + ".set." + e.key(), msg);
    if (b.protocol && starts_with_key(e.key(), "protocol"))
      throw CaseError(e.file(), e.line(), entry + "." + e.key(), msg);
    if (starts_with_key(e.key(), "ucs") || starts_with_key(e.key(), "specimen.seed") ||
        starts_with_key(e.key(), "name"))
      throw CaseError(e.file(), e.line(), entry + "." + e.key(), msg);
    if (!s.base_file.empty()) throw CaseError(s.base_file.string(), e.line(), e.key(), msg);
    throw CaseError(e.file(), e.line(), "base." + e.key(), msg);
  }
}

}  // namespace

Case resolve_with_ucs(const Study &study, const StudyCase &c, double ucs) {
  return parse_study_case(study, c, ucs);
}

Study parse_study(const std::string &yaml, const std::filesystem::path &file) {
  Study s;
  s.file = file;
  s.text = yaml;
  const std::string file_name = file.string();
  const YAML::Node root = load_yaml_text(yaml, file_name);
  if (root.IsNull())
    throw CaseError(file_name, 1, "(document)",
                    "the study file is empty; expected keys name, base, cases, ...");
  ReadContext ctx;
  ctx.file = file_name;
  ctx.base_dir = file.parent_path().string();
  StudyHead head;
  study_table().read(root, ctx, head);
  s.name = head.name.empty() ? file.stem().string() : head.name;
  s.ucs_case = head.ucs_case;
  s.quick = head.quick;

  const YAML::Node base = root["base"];
  if (base.IsScalar()) {
    fs::path p(base.Scalar());
    if (p.is_relative()) p = file.parent_path() / p;
    s.base_file = p.lexically_normal();
    s.base_text = read_input_file(s.base_file, file_name, line_of(base), "base", "base case file");
    load_case(s.base_file);  // its own errors name its own file
  } else if (!base.IsMap()) {
    throw CaseError(file_name, line_of(base), "base",
                    "expected the path of a case file or an inline case mapping");
  }

  std::optional<std::vector<std::uint64_t>> study_seeds;
  if (root["seeds"].IsDefined()) study_seeds = read_seeds(root["seeds"], ctx, "seeds", line_of(root));

  const YAML::Node cases = root["cases"];
  if (!cases.IsSequence() || cases.size() == 0)
    throw CaseError(
        file_name, line_of(cases), "cases",
        "expected a non-empty list of entries, e.g. '- name: triaxial_{p}' with `vary: {p: [...]}`");
  std::map<std::string, std::size_t> names;  // case name -> entry
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const YAML::Node entry = cases[k];
    ReadContext ec = ctx;
    ec.prefix = "cases[" + std::to_string(k) + "]";
    if (!entry.IsMap())
      throw CaseError(file_name, line_of(entry), ec.prefix,
                      "expected a mapping with at least `name`, e.g. '- name: ucs'");
    EntryHead eh;
    entry_table().read(entry, ec, eh);
    s.entry_names.push_back(eh.name);
    const Variables vars = read_variables(entry, ec);
    const std::vector<std::uint64_t> seeds =
        entry["seeds"].IsDefined() ? read_seeds(entry["seeds"], ec, ec.prefix + ".seeds", line_of(entry))
                                   : study_seeds.value_or(std::vector<std::uint64_t>{});
    read_set_keys(entry, ec, !seeds.empty());
    const YAML::Node protocol = entry["protocol"];
    if (protocol.IsDefined() && !protocol.IsSequence())
      throw CaseError(file_name, line_of(protocol), ec.prefix + ".protocol", "expected a list of stages");

    // Every combination: the rows, then the vary lists (the last fastest), then the seeds.
    std::vector<std::map<std::string, std::size_t>> combos(1);
    if (vars.rows > 0) {
      combos.clear();
      for (std::size_t r = 0; r < vars.rows; ++r) {
        std::map<std::string, std::size_t> m;
        for (const std::string &n : vars.row_names) m[n] = r;
        combos.push_back(m);
      }
    }
    for (const auto &[name, count] : vars.vary) {
      std::vector<std::map<std::string, std::size_t>> next;
      for (const auto &m : combos) {
        for (std::size_t i = 0; i < count; ++i) {
          auto n = m;
          n[name] = i;
          next.push_back(n);
        }
      }
      combos = next;
    }
    const int name_line = line_of(entry["name"]);
    for (const auto &combo : combos) {
      StudyCase base_case;
      base_case.entry = k;
      base_case.choice = combo;
      for (const auto &[name, index] : combo) {
        const YAML::Node v = vars.rows > 0 && std::find(vars.row_names.begin(), vars.row_names.end(), name) !=
                                                  vars.row_names.end()
                                 ? entry["rows"][index][name]
                                 : entry["vary"][name][index];
        base_case.values[name] = v.Scalar();
      }
      const std::string stem = format_name(eh.name, base_case.values, ec, name_line);
      const std::vector<std::uint64_t> case_seeds = seeds.empty() ? std::vector<std::uint64_t>{0} : seeds;
      for (std::uint64_t seed : case_seeds) {
        StudyCase c = base_case;
        c.seed_given = !seeds.empty();
        c.seed = seed;
        c.name = seeds.size() > 1 ? stem + "_s" + std::to_string(seed) : stem;
        if (!is_folder_name(c.name))
          throw CaseError(file_name, name_line, ec.prefix + ".name",
                          "case name '" + c.name +
                              "' is not a folder name: letters, digits, '_', '-', '.' (and not 'cases')");
        auto [it, fresh] = names.emplace(c.name, k);
        if (!fresh)
          throw CaseError(file_name, name_line, ec.prefix + ".name",
                          "case name '" + c.name + "' is given twice (also by cases[" +
                              std::to_string(it->second) + "]); put what varies in the name, e.g. '" +
                              eh.name + "_{" + (combo.empty() ? std::string("v") : combo.begin()->first) +
                              "}'");
        s.cases.push_back(c);
      }
    }
  }

  for (StudyCase &c : s.cases) {
    c.resolved = parse_study_case(s, c, std::nullopt);
    c.seed = c.resolved.dem.specimen.seed;
    c.uses_ucs = !c.resolved.notes.empty();
  }

  if (!s.ucs_case.empty()) {
    const int line = line_of(root["ucs_case"]);
    auto it = std::find(s.entry_names.begin(), s.entry_names.end(), s.ucs_case);
    if (it == s.entry_names.end()) {
      const std::string near = nearest(s.ucs_case, s.entry_names);
      throw CaseError(file_name, line, "ucs_case",
                      "no entry is named '" + s.ucs_case + "'" +
                          (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                          "; entries: " + join(s.entry_names));
    }
    const std::size_t entry = static_cast<std::size_t>(it - s.entry_names.begin());
    std::vector<std::size_t> sources;
    for (std::size_t i = 0; i < s.cases.size(); ++i) {
      if (s.cases[i].entry != entry) continue;
      if (s.cases[i].uses_ucs)
        throw CaseError(file_name, line, "ucs_case",
                        "case '" + s.cases[i].name +
                            "' gives stresses as fractions of UCS itself, so it cannot set the UCS");
      sources.push_back(i);
    }
    for (StudyCase &c : s.cases) {
      if (!c.uses_ucs) continue;
      for (std::size_t i : sources)
        if (s.cases[i].seed == c.seed) c.ucs_sources.push_back(i);
      if (c.ucs_sources.empty()) c.ucs_sources = sources;
    }
  }
  return s;
}

Study load_study(const std::filesystem::path &file) {
  return parse_study(read_input_file(file, file.string(), 1, "(file)", "study file"), file);
}

void print_study_keys(std::ostream &os) {
  const StudyHead head;
  const EntryHead entry;
  print_key_docs(os, study_table().title(), study_table().docs(head));
  print_key_docs(os, entry_table().title(), entry_table().docs(entry, "cases[]"));
}

}  // namespace rockcreep::coupling
