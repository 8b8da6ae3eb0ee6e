// Helpers shared by the coupling tests: scratch folders, files, running commands.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace rockcreep::coupling::testing {

namespace fs = std::filesystem;

inline fs::path source_dir() {
  const char *env = std::getenv("ROCKCREEP_SOURCE_DIR");
  return env ? fs::path(env) : fs::path(ROCKCREEP_TEST_SOURCE_DIR);
}
inline fs::path binary_dir() {
  const char *env = std::getenv("ROCKCREEP_BINARY_DIR");
  return env ? fs::path(env) : fs::path(ROCKCREEP_TEST_BINARY_DIR);
}
inline fs::path rockcreep_exe() { return binary_dir() / "rockcreep"; }
inline fs::path data_dir() { return source_dir() / "tests" / "coupling" / "data"; }

// A fresh, empty folder for one test, removed afterwards.
class ScratchDir {
 public:
  ScratchDir() {
    const auto *info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "." + info->name();
    for (char &c : name) {
      if (c == '/') c = '_';
    }
    path_ = binary_dir() / "test_scratch" / (name + "." + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path &path() const { return path_; }
  fs::path operator/(const std::string &name) const { return path_ / name; }

 private:
  fs::path path_;
};

inline void write_text(const fs::path &p, const std::string &text) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p);
  out << text;
}

inline std::string read_text(const fs::path &p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct CommandResult {
  int status = -1;     // exit status
  std::string output;  // stdout and stderr together
};

// Runs a shell command, capturing stdout and stderr.
inline CommandResult run_command(const std::string &command) {
  CommandResult r;
  FILE *pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int raw = ::pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

inline std::string quoted(const fs::path &p) { return "'" + p.string() + "'"; }

// Debian's python3 (sees python3-h5py); the pyenv python3 on PATH does not.
inline const char *system_python() { return "/usr/bin/python3"; }

// A minimal valid case (inline material) that tests extend.
// `specimen_extra` adds keys to the specimen mapping ("seed: 3, resolution: 0.8").
inline std::string minimal_case(const std::string &extra = "", const std::string &specimen_extra = "") {
  return "name: tiny\n"
         "specimen: {diameter: 20 mm, height: 40 mm" +
         (specimen_extra.empty() ? std::string() : ", " + specimen_extra) +
         "}\n"
         "material: {reference_ucs: 40 MPa}\n"
         "protocol:\n"
         "  - ramp: {axial_strain_rate: 0.05 1/s}\n" +
         extra;
}

// The data members of `struct <name> { ... };` in a source header, in order: every declaration line
// "type a = 1, b = 2;  // comment" gives a and b (types: double, int, bool, std::string, std::[u]intN_t,
// or a capitalised name such as Vec3 or an enum). Used to catch fields an engine adds later.
inline std::vector<std::string> struct_fields(const std::string &header, const std::string &name) {
  const std::string text = read_text(source_dir() / header);
  const std::size_t begin = text.find("struct " + name + " {");
  EXPECT_NE(begin, std::string::npos) << name << " in " << header;
  if (begin == std::string::npos) return {};
  std::istringstream body(text.substr(begin, text.find("\n};", begin) - begin));
  auto is_type = [](const std::string &t) {
    if (t == "double" || t == "int" || t == "bool" || t == "std::string") return true;
    if (t.rfind("std::int", 0) == 0 || t.rfind("std::uint", 0) == 0)
      return t.size() > 2 && t.substr(t.size() - 2) == "_t";
    return !t.empty() && std::isupper(static_cast<unsigned char>(t[0])) &&
           t.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_") ==
               std::string::npos;
  };
  std::vector<std::string> out;
  std::string line;
  std::getline(body, line);  // "struct X {"
  while (std::getline(body, line)) {
    line = line.substr(0, line.find("//"));
    const std::size_t b = line.find_first_not_of(" \t");
    const std::size_t e = line.find_last_not_of(" \t");
    if (b == std::string::npos || line[e] != ';') continue;
    line = line.substr(b, e - b);  // without the ';'
    const std::size_t space = line.find(' ');
    if (space == std::string::npos || !is_type(line.substr(0, space))) continue;
    std::stringstream names(line.substr(space + 1));
    for (std::string item; std::getline(names, item, ',');) {
      const std::size_t nb = item.find_first_not_of(' ');
      const std::size_t ne = item.find_first_of(" ={", nb);
      out.push_back(item.substr(nb, ne == std::string::npos ? std::string::npos : ne - nb));
    }
  }
  return out;
}

}  // namespace rockcreep::coupling::testing
