// `rockcreep report`: the quick study's run folders in, figures and tables out; each table value traced
// to the runs it came from.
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

// The quick study (validation/studies/quick.yaml: the 20 x 40 mm specimen, UCS on seeds 8 and 9, a
// 10 MPa triaxial test, creep at 70% on both seeds and at 80%) into `dir`/quick.
fs::path make_runs(const ScratchDir &dir) {
  const auto r = run_command(quoted(rockcreep_exe()) + " study " +
                             quoted(testing::source_dir() / "validation" / "studies" / "xu2024.yaml") +
                             " --quick -j 2 --out " + quoted(dir / "quick"));
  EXPECT_EQ(r.status, 0) << r.output;
  return dir / "quick";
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
  EXPECT_NE(r.output.find("3 creep, 3 strength runs"), std::string::npos) << r.output;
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
ucs = [s('ucs_s8')['ucs_pa'], s('ucs_s9')['ucs_pa']]
tri = s('triaxial_10')
row = {r['quantity']: r for r in t['headline']}
mean = sum(ucs) / 2
sd = abs(ucs[0] - ucs[1]) / math.sqrt(2)
assert row['UCS (MPa)']['rockcreep'].startswith('%.3g ± %.2g (n=2)' % (mean / 1e6, sd / 1e6)), row['UCS (MPa)']
ens = {e['quantity']: e for e in t['ensembles']}
assert abs(ens['UCS (MPa)']['mean'] - mean / 1e6) < 1e-9 and ens['UCS (MPa)']['seeds'] == [8, 9], ens['UCS (MPa)']
assert abs(ens['UCS (MPa)']['min'] - min(ucs) / 1e6) < 1e-9 and abs(ens['UCS (MPa)']['sd'] - sd / 1e6) < 1e-9
q = (tri['peak_axial_stress_pa'] - mean) / 10e6
phi = math.degrees(math.asin((q - 1) / (q + 1)))
got = float(row['friction angle from the triaxial peaks (°)']['rockcreep'])
assert abs(got - phi) < 0.05, (got, phi)
c7, c8 = s('creep_uniaxial_70_s8'), s('creep_uniaxial_70_s9')
assert c7['status'] == 'failed' and c8['status'] == 'failed', (c7['status'], c8['status'])
tf = ens['t_f at 70% UCS (s)']
assert tf['n'] == 2 and abs(tf['mean'] - (c7['time_to_failure_s'] + c8['time_to_failure_s']) / 2) < 1e-6 * tf['mean'], tf
geo = math.sqrt(c7['secondary_axial_strain_rate_per_s'] * c8['secondary_axial_strain_rate_per_s'])
rate = float(row['secondary axial creep rate at 70% UCS (1/s)']['rockcreep'])
assert abs(rate - geo) < 0.01 * geo, (rate, geo)
assert row['secondary axial creep rate at 70% UCS (1/s)']['reference'] == '5.79e-9'
assert t['findings'], 'no findings'
for f in t['findings']:
    assert f['measured'] and f['verdict'] in ('agrees', 'differs'), f
names = [f['finding'] for f in t['findings']]
assert 'tensile cracks dominate creep failure' in names and 'lateral creep rate above axial' in names, names
assert not any(n.startswith('no failure') for n in names), names  # no run at 50 or 60%
assert t['code_versions'] and t['code_versions'][0].startswith('rockcreep '), t['code_versions']
kinds = sorted(r['kind'] for r in t['runs'])
assert kinds == ['creep'] * 3 + ['strength'] * 3, kinds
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
