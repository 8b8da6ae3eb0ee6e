// `rockcreep report`: run folders in, figures and tables out; each table value traced to the runs.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/coupling/test_util.h"

namespace rockcreep::coupling {
namespace {

namespace fs = std::filesystem;
using testing::quoted;
using testing::rockcreep_exe;
using testing::run_command;
using testing::ScratchDir;

std::string small_case(const std::string &name, const std::string &protocol) {
  const fs::path material =
      testing::source_dir() / "validation" / "materials" / "xu2024_sandstone_table2.yaml";
  return "name: " + name + "\nengine: dem\nspecimen: {diameter: 20 mm, height: 40 mm, seed: 7}\nmaterial: " +
         material.string() + "\nucs: 37 MPa\nprotocol:\n" + protocol +
         "dem:\n  solver: {creep_scheme: fast, threads: 1}\noutput:\n  snapshots: 0\n";
}

// Three runs of the small specimen into `dir`/runs: uniaxial and 5 MPa triaxial compression, and creep
// at 60% of its UCS until failure.
fs::path make_runs(const ScratchDir &dir) {
  const std::pair<const char *, std::string> cases[] = {
      {"ucs", "  - ramp: {axial_strain_rate: 0.5 1/s, post_peak_fraction: 0.7, max_axial_strain: 0.02}\n"},
      {"triaxial_5",
       "  - confine: {pressure: 5 MPa}\n"
       "  - ramp: {axial_strain_rate: 0.5 1/s, post_peak_fraction: 0.7, max_axial_strain: 0.03}\n"},
      {"creep_60", "  - ramp: {axial_stress: 0.6 UCS}\n  - hold: {until: failure, max_duration: 1e12 s}\n"},
  };
  for (const auto &[name, protocol] : cases) {
    const fs::path file = dir / "cases" / (std::string(name) + ".yaml");
    testing::write_text(file, small_case(name, protocol));
    const auto r = run_command(quoted(rockcreep_exe()) + " run " + quoted(file) + " --out " +
                               quoted(dir / "runs" / name));
    EXPECT_EQ(r.status, 0) << r.output;
  }
  return dir / "runs";
}

std::string report(const fs::path &runs, const fs::path &out, const std::string &extra = "") {
  return quoted(rockcreep_exe()) + " report " + quoted(runs) + " --out " + quoted(out) + extra;
}

TEST(coupling_Report, FiguresAndTablesComeFromTheRuns) {
  ScratchDir dir;
  const fs::path runs = make_runs(dir);
  const fs::path out = dir / "report";
  auto r = run_command(report(runs, out));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("1 creep, 2 strength runs"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out.string() + ".part"));
  // Every image the page shows exists and is a PNG; the figures these three runs allow are there; the
  // headline UCS is the run's, the friction angle is that of the line through the two peaks, and every
  // finding has a measured value and a verdict.
  const char *script = R"PY(
import json, math, os, re, sys
runs, out = sys.argv[1], sys.argv[2]
page = open(os.path.join(out, 'index.html')).read()
imgs = re.findall(r'<img src="([^"]+)"', page)
assert imgs, 'no figures in index.html'
for i in imgs:
    with open(os.path.join(out, i), 'rb') as f:
        assert f.read(8) == b'\x89PNG\r\n\x1a\n', i
t = json.load(open(os.path.join(out, 'tables.json')))
need = ['fig05a_uniaxial_stress_strain.png', 'fig06_triaxial_stress_strain.png', 'fig07_strength_envelope.png',
        'fig09_creep_curves.png', 'fig10_creep_rate_histories.png', 'fig12_volumetric_strain.png',
        'fig13_cracks_normalised_time.png', 'fig14_cracks_by_mode.png', 'fig15_crack_maps_creep.png']
missing = [n for n in need if n not in t['figures']]
assert not missing, missing
assert sorted(os.path.basename(i) for i in imgs) == sorted(t['figures'])
s = lambda n: json.load(open(os.path.join(runs, n, 'summary.json')))
ucs, tri = s('ucs'), s('triaxial_5')
row = {r['quantity']: r for r in t['headline']}
assert row['UCS (MPa)']['rockcreep'].startswith('%.3g' % (ucs['ucs_pa'] / 1e6)), row['UCS (MPa)']
q = (tri['peak_axial_stress_pa'] - ucs['ucs_pa']) / 5e6
phi = math.degrees(math.asin((q - 1) / (q + 1)))
got = float(row['friction angle from the triaxial peaks (°)']['rockcreep'])
assert abs(got - phi) < 0.05 * phi + 0.1, (got, phi)
creep = s('creep_60')
assert creep['status'] == 'failed', creep['status']
tf = row['time to failure at 60% UCS (s)']['rockcreep']
short = ('%.3g' % creep['time_to_failure_s']).replace('e+0', 'e').replace('e+', 'e')
assert tf == short + ' (1/1 failed)', (tf, short)
assert t['findings'], 'no findings'
for f in t['findings']:
    assert f['measured'] and f['verdict'] in ('agrees', 'differs'), f
names = [f['finding'] for f in t['findings']]
assert 'no failure at 50 and 60% of UCS' in names and 'tensile cracks dominate creep failure' in names, names
nofail = [f for f in t['findings'] if f['finding'].startswith('no failure')][0]
assert nofail['verdict'] == 'differs' and '60%: 1/1 failed' in nofail['measured'], nofail
assert t['code_versions'] and t['code_versions'][0].startswith('rockcreep '), t['code_versions']
kinds = sorted(r['kind'] for r in t['runs'])
assert kinds == ['creep', 'strength', 'strength'], kinds
print('report ok:', len(imgs), 'figures,', len(t['findings']), 'findings, friction angle', got, 'vs', round(phi, 2))
)PY";
  testing::write_text(dir / "check.py", script);
  const auto py = run_command(std::string(testing::system_python()) + " " + quoted(dir / "check.py") + " " +
                              quoted(runs) + " " + quoted(out));
  EXPECT_EQ(py.status, 0) << py.output;
  std::printf("%s", py.output.c_str());
  // A second report into the same folder needs --force, and then replaces it whole.
  testing::write_text(out / "keep.txt", "mine");
  r = run_command(report(runs, out));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("exists (use --force"), std::string::npos) << r.output;
  EXPECT_EQ(testing::read_text(out / "keep.txt"), "mine");
  r = run_command(report(runs, out, " --force"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "keep.txt"));
  EXPECT_TRUE(fs::exists(out / "index.html"));
}

TEST(coupling_Report, BadInputIsExitTwoAndWritesNothing) {
  ScratchDir dir;
  // No such folder; a folder without run folders; an unknown option.
  auto r = run_command(report(dir / "nope", dir / "a"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("nope: no such folder"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "a"));
  fs::create_directories(dir / "empty" / "sub");
  r = run_command(report(dir / "empty", dir / "b"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no DEM run folder"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "b"));
  EXPECT_FALSE(fs::exists(dir / "b.part"));
  r = run_command(report(dir / "empty", dir / "d", " --bogus"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("unknown option '--bogus'"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace rockcreep::coupling
