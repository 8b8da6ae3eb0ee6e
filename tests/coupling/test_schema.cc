// The generic declarative-table reader, on a toy table: each class of error, defaults, write-back.
#include <gtest/gtest.h>

#include <sstream>

#include "coupling/schema.h"

namespace rockcreep::coupling {
namespace {

enum class Mode { Fast, Slow };

struct Inner {
  double length = 1.0;
  int count = 3;
};

struct Toy {
  Inner inner;
  double copy_of_length = 0;
  bool flag = false;
  Mode mode = Mode::Fast;
  double ratio = 0.5;
  std::string label;
  std::string file;
};

// clang-format off
const Table<Toy> &toy_table() {
  static const Table<Toy> t("Toy", {
    quantity<Toy>("geometry.length", Dimension::Length, Range::positive(), kEngine, "a length", field(&Toy::inner, &Inner::length) + field(&Toy::copy_of_length)),
    integer<Toy>("geometry.count", Range::closed(1, 10), kRequired, "a count", field(&Toy::inner, &Inner::count)),
    boolean<Toy>("flag", "true", "a flag", field(&Toy::flag)),
    choice<Toy>("mode", {"fast", "slow"}, kEngine, "a mode", field(&Toy::mode)),
    number<Toy>("ratio", Range::left_open(0, 1), "0.25", "a ratio", field(&Toy::ratio)),
    text<Toy>("label", kNone, "a label", field(&Toy::label)),
    file_path<Toy>("file", kNone, "a file", field(&Toy::file)),
  });
  return t;
}
// clang-format on

Toy read_toy(const std::string &yaml) {
  Toy t;
  ReadContext ctx;
  ctx.file = "toy.yaml";
  ctx.base_dir = "/data/cases";
  toy_table().read(YAML::Load(yaml), ctx, t);
  return t;
}

CaseError toy_error(const std::string &yaml) {
  try {
    read_toy(yaml);
  } catch (const CaseError &e) {
    return e;
  }
  ADD_FAILURE() << "no CaseError for:\n" << yaml;
  return CaseError("", 0, "", "");
}

TEST(coupling_Schema, ReadsNestedKeysAndFillsDefaults) {
  const Toy t = read_toy("geometry: {length: 20 mm, count: 4}\nmode: slow\nfile: ../x.csv\n");
  EXPECT_DOUBLE_EQ(t.inner.length, 0.02);
  EXPECT_DOUBLE_EQ(t.copy_of_length, 0.02) << "a key bound to two fields sets both";
  EXPECT_EQ(t.inner.count, 4);
  EXPECT_EQ(t.mode, Mode::Slow);
  EXPECT_TRUE(t.flag) << "text default 'true'";
  EXPECT_DOUBLE_EQ(t.ratio, 0.25) << "text default '0.25'";
  EXPECT_EQ(t.file, "/data/x.csv") << "paths resolve against the file's folder";
  EXPECT_TRUE(t.label.empty());
}

TEST(coupling_Schema, EngineDefaultKeepsTheStructValueAndSyncsBoundFields) {
  const Toy t = read_toy("geometry: {count: 2}\n");
  EXPECT_DOUBLE_EQ(t.inner.length, 1.0);
  EXPECT_DOUBLE_EQ(t.copy_of_length, 1.0);
  EXPECT_EQ(t.mode, Mode::Fast);
}

TEST(coupling_Schema, UnknownKeySuggestsTheNearest) {
  const CaseError e = toy_error("geometry:\n  count: 2\n  lenght: 3 mm\n");
  EXPECT_EQ(e.file(), "toy.yaml");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "geometry.lenght");
  EXPECT_NE(e.message().find("did you mean 'length'?"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("allowed here: length, count"), std::string::npos) << e.what();
}

TEST(coupling_Schema, UnknownKeyAtTheWrongLevelPointsToItsPlace) {
  const CaseError e = toy_error("geometry: {count: 2}\nlength: 3 mm\n");
  EXPECT_EQ(e.key(), "length");
  EXPECT_NE(e.message().find("did you mean 'geometry.length'?"), std::string::npos) << e.what();
}

TEST(coupling_Schema, MissingRequiredKey) {
  const CaseError e = toy_error("geometry:\n  length: 3 mm\n");
  EXPECT_EQ(e.key(), "geometry.count");
  EXPECT_EQ(e.line(), 2) << "points at the mapping the key belongs in";
  EXPECT_NE(e.message().find("required"), std::string::npos);
  EXPECT_NE(e.message().find("an integer"), std::string::npos);
}

TEST(coupling_Schema, WrongTypeOfNode) {
  EXPECT_NE(toy_error("geometry: {count: [1, 2]}").message().find("got a list"), std::string::npos);
  EXPECT_NE(toy_error("geometry: 5").message().find("expected a mapping with keys length, count"),
            std::string::npos);
  EXPECT_NE(toy_error("geometry: {count: }").message().find("has no value"), std::string::npos);
}

TEST(coupling_Schema, WrongScalarTypes) {
  EXPECT_NE(toy_error("geometry: {count: 1.5}").message().find("expected an integer, got '1.5'"),
            std::string::npos);
  EXPECT_NE(toy_error("geometry: {count: 2}\nflag: maybe").message().find("true or false"),
            std::string::npos);
  const CaseError e = toy_error("geometry: {count: 2}\nmode: slwo");
  EXPECT_NE(e.message().find("did you mean 'slow'"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("one of: fast, slow"), std::string::npos) << e.what();
}

TEST(coupling_Schema, OutOfRangeNamesTheRange) {
  const CaseError e = toy_error("geometry: {count: 11}");
  EXPECT_EQ(e.key(), "geometry.count");
  EXPECT_NE(e.message().find("must be in [1, 10]"), std::string::npos) << e.what();
  EXPECT_NE(toy_error("geometry: {count: 2, length: 0 mm}").message().find("must be > 0 m"),
            std::string::npos);
  // (0, 1]: 1 is in, 0 is out.
  EXPECT_DOUBLE_EQ(read_toy("geometry: {count: 2}\nratio: 1").ratio, 1.0);
  EXPECT_NE(toy_error("geometry: {count: 2}\nratio: 0").message().find("in (0, 1]"), std::string::npos);
}

TEST(coupling_Schema, UnitErrorsCarryTheKey) {
  const CaseError e = toy_error("geometry: {count: 2, length: 3 MPa}");
  EXPECT_EQ(e.key(), "geometry.length");
  EXPECT_NE(e.message().find("stress unit"), std::string::npos);
  EXPECT_EQ(std::string(e.what()).rfind("toy.yaml:1: geometry.length: ", 0), 0u) << e.what();
}

TEST(coupling_Schema, DuplicateKey) {
  const CaseError e = toy_error("geometry: {count: 2}\nratio: 0.5\nratio: 0.6\n");
  EXPECT_EQ(e.key(), "ratio");
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(e.message().find("duplicate"), std::string::npos);
}

TEST(coupling_Schema, NotAMapping) {
  const CaseError e = toy_error("- a\n- b\n");
  EXPECT_EQ(e.key(), "(document)");
  EXPECT_NE(e.message().find("expected a mapping"), std::string::npos);
}

TEST(coupling_Schema, WriteThenReadGivesTheSameValues) {
  const Toy a =
      read_toy("geometry: {length: 20 mm, count: 4}\nmode: slow\nflag: false\nlabel: hello world\n");
  YAML::Emitter out;
  out << YAML::BeginMap;
  toy_table().write(out, a, "", {});
  out << YAML::EndMap;
  const std::string text = out.c_str();
  EXPECT_NE(text.find("length: 0.02 m"), std::string::npos) << text;
  const Toy b = read_toy(text);
  EXPECT_EQ(b.inner.length, a.inner.length);
  EXPECT_EQ(b.inner.count, a.inner.count);
  EXPECT_EQ(b.mode, a.mode);
  EXPECT_EQ(b.flag, a.flag);
  EXPECT_EQ(b.ratio, a.ratio);
  EXPECT_EQ(b.label, a.label);
}

TEST(coupling_Schema, DocsListEveryKeyWithDefaults) {
  std::ostringstream os;
  print_key_docs(os, "Toy", toy_table().docs(Toy{}));
  const std::string doc = os.str();
  for (const auto &k : toy_table().keys())
    EXPECT_NE(doc.find("`" + k.path + "`"), std::string::npos) << k.path;
  EXPECT_NE(doc.find("| 1 m |"), std::string::npos) << "engine default read from the struct\n" << doc;
  EXPECT_NE(doc.find("| required |"), std::string::npos);
}

TEST(coupling_Schema, NearestUsesTranspositionsAndIgnoresFarWords) {
  EXPECT_EQ(nearest("diamter", {"shape", "diameter", "height"}), "diameter");
  EXPECT_EQ(nearest("hieght", {"shape", "diameter", "height"}), "height");
  EXPECT_EQ(nearest("Diameter", {"diameter"}), "diameter");
  EXPECT_EQ(nearest("colour", {"shape", "diameter", "height"}), "");
  EXPECT_EQ(nearest("x", {"y", "seed"}), "y");
}

}  // namespace
}  // namespace rockcreep::coupling
