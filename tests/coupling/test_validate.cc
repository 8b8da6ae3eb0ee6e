// `rockcreep validate`: the quick suite end to end (calibration, DEM runs, FEM fit and predictions,
// checks, laws, report page), a second run that reuses every step, bad suites, and the report page from a
// fixture.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "coupling/runner.h"
#include "tests/coupling/test_util.h"

namespace rockcreep::coupling {
namespace {

namespace fs = std::filesystem;
using testing::quoted;
using testing::rockcreep_exe;
using testing::run_command;
using testing::ScratchDir;

std::string validate(const fs::path &suite, const fs::path &out, const std::string &extra = "") {
  return quoted(rockcreep_exe()) + " validate " + quoted(suite) + " --out " + quoted(out) + extra;
}

fs::path suites() { return testing::source_dir() / "validation" / "suites"; }

TEST(coupling_Validate, QuickSuiteChecksBothEnginesAgainstTheLabAndResumes) {
  ScratchDir dir;
  const fs::path out = dir / "v";
  auto r = run_command(validate(suites() / "xu2024_sandstone.yaml", out, " --quick -j 2"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("group "), std::string::npos) << r.output;  // the checks table is printed
  for (const char *f :
       {"calibration.yaml", "material.yaml", "study.yaml", "runs/study.json", "validation.json", "checks.csv",
        "checks.md", "report/index.html", "report/checks.csv"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  EXPECT_EQ(fs::is_regular_file(out / "material_fem.yaml"), Engines::fem_built());
  // The checks against the data they come from:
  //  - the lab's semi-log slope is the least-squares slope of log10 rate on sigma1 over the three rows of
  //    the data file; the DEM, calibrated on 70% and 90%, has it within the suite's 30%;
  //  - the calibration rows: the DEM's UCS within the suite's 5% of the lab's 47.27 MPa;
  //  - the DEM's Monkman-Grant constant is the geometric mean of its creep runs' rate x t_f;
  //  - each row's status follows from its engines' verdicts, and the summary counts them.
  const char *script = R"PY(
import csv, json, math, os, sys
out, fem_built = sys.argv[1], sys.argv[2] == '1'
v = json.load(open(os.path.join(out, 'validation.json')))
rows = {(c['quantity'], c['test']): c for c in v['checks']}
s1 = [33.089, 37.816, 42.543]; r = [math.log10(x) for x in (5.79e-9, 3.32e-8, 1.10e-7)]
m = sum(s1) / 3; mr = sum(r) / 3
slope = sum((a - m) * (b - mr) for a, b in zip(s1, r)) / sum((a - m) ** 2 for a in s1)
sl = rows[('semi-log slope', 'creep set')]
assert abs(sl['lab'] - slope) < 1e-3 * slope, (sl['lab'], slope)
assert sl['dem_pass'] is True and abs(sl['dem'] / slope - 1) <= 0.3, sl
ucs = rows[('UCS', 'uniaxial')]
assert ucs['group'] == 'calibration' and abs(ucs['lab'] - 47.27) < 1e-9, ucs
assert ucs['dem_pass'] is True and abs(ucs['dem'] / 47.27 - 1) <= 0.05, ucs
dem = [c['dem'] for c in v['creep'] if c['dem'] and c['dem']['failed']]
assert len(dem) == 3, v['creep']
c = math.exp(sum(math.log(d['min_axial_rate'] * d['time_to_failure']) for d in dem) / 3)
mg = rows[('Monkman-Grant constant', 'creep set')]
assert abs(mg['dem'] / c - 1) < 1e-6, (mg, c)
pred = rows[('secondary axial rate', 'creep_80 (80% UCS)')]
assert pred['group'] == 'creep' and pred['lab'] == 3.32e-8 and pred['dem'] > 0, pred
for row in v['checks']:
    verdicts = [p for p in (row['dem_pass'], row['fem_pass']) if p is not None]
    if row['status'] == 'info':
        continue
    if not verdicts:
        assert row['status'] == 'not run', row
    elif all(verdicts):
        assert row['status'] == 'pass', row
    else:
        assert row['status'] in ('fail', 'not reached'), row
n = {k: sum(1 for x in v['checks'] if x['status'] == k) for k in ('pass', 'fail', 'not reached', 'not run')}
sm = v['summary']
assert (sm['passed'], sm['failed'], sm['not_reached'], sm['not_run']) == (n['pass'], n['fail'], n['not reached'], n['not run']), sm
assert sm['checks'] == len(v['checks'])
with open(os.path.join(out, 'checks.csv')) as f:
    assert len(list(csv.DictReader(f))) == len(v['checks'])
if fem_built:
    assert v['fem_material'] == 'material_fem.yaml'
    fem = [c['fem'] for c in v['creep']]
    assert all(f and f['min_axial_rate'] > 0 for f in fem), fem
    assert ucs['fem'] > 0
else:
    assert all(x['fem'] is None for x in v['checks']), 'FEM values without the FEM'
page = open(os.path.join(out, 'report', 'index.html')).read()
for fig in ('strength_envelope', 'creep_rate_vs_stress', 'time_to_failure_vs_stress', 'static_fatigue'):
    assert fig + '.png' in page, fig
    assert open(os.path.join(out, 'report', 'figures', fig + '.png'), 'rb').read(8) == b'\x89PNG\r\n\x1a\n'
print('ok')
)PY";
  testing::write_text(dir / "check.py", script);
  auto c = run_command(std::string(testing::system_python()) + " " + quoted(dir / "check.py") + " " +
                       quoted(out) + (Engines::fem_built() ? " 1" : " 0"));
  EXPECT_EQ(c.status, 0) << c.output;
  EXPECT_NE(c.output.find("ok"), std::string::npos) << c.output;
  // Again into the same folder: the calibration, the runs and the FEM fit are reused, the checks the same.
  const std::string checks = testing::read_text(out / "checks.csv");
  r = run_command(validate(suites() / "xu2024_sandstone.yaml", out, " --quick"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("calibration: reusing"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("skip ucs (complete"), std::string::npos) << r.output;
  if (Engines::fem_built()) {
    EXPECT_NE(r.output.find("FEM fit: reusing"), std::string::npos) << r.output;
  }
  EXPECT_EQ(testing::read_text(out / "checks.csv"), checks);
}

// A static-fatigue dataset and a creep-curve dataset (synthetic, in the test's folder) are predicted by
// creep runs: a fatigue point that failed gets a time-to-failure check, a run-out a "no failure by" check
// that the DEM passes when its hold outlasts the run-out without failing; a curve's creep stage gives its
// lab rate, time of the minimum and t_f (it ends in tertiary creep) and the DEM runs at its sigma1.
TEST(coupling_Validate, StaticFatigueAndCreepCurveDatasetsArePredicted) {
  ScratchDir dir;
  const fs::path lab = testing::source_dir() / "validation" / "data" / "lab";
  testing::write_text(
      dir / "fatigue.csv",
      "# kind: static_fatigue\n# source: synthetic points for this test, not measured\n"
      "test,stress_ratio [-],time_to_failure [s],no_failure_by [d]\nsf90,0.9,2000,\nsf40,0.4,,1\n");
  // A creep curve (synthetic): a ramp, then a hold at 30 MPa whose axial strain is
  // 0.003 + 1e-8 t - 1e-4 ln(1 - t/1e5), lateral strain -(0.0009 + 2e-8 t - 2e-4 ln(1 - t/1e5)), to t =
  // 99,900 s: its rate, 1e-8 + 1e-4/(1e5 - t), is least at the start of [0.1 T, 0.9 T] (1.111e-8 1/s at 0.1
  // T) and grows tenfold at the end (it failed).
  {
    std::string curve =
        "# kind: creep_curve\n# source: synthetic curve for this test, not measured\n"
        "test,stage,time [s],axial_strain [-],lateral_strain [-],sigma1 [MPa]\n";
    char line[256];
    for (int i = 0; i <= 10; ++i) {
      std::snprintf(line, sizeof line, "c30,0,%.6g,%.9g,%.9g,%.6g\n", 3.0 * i, 0.003 * i / 10,
                    -0.0009 * i / 10, 3.0 * i);
      curve += line;
    }
    for (int i = 0; i <= 400; ++i) {
      const double t = 99900.0 * i / 400, l = std::log(1 - t / 1e5);
      std::snprintf(line, sizeof line, "c30,1,%.9g,%.9g,%.9g,30\n", 30 + t, 0.003 + 1e-8 * t - 1e-4 * l,
                    -(0.0009 + 2e-8 * t - 2e-4 * l));
      curve += line;
    }
    testing::write_text(dir / "curve.csv", curve);
  }
  testing::write_text(
      dir / "suite.yaml",
      "name: fatigue\nbase_case: " +
          (testing::source_dir() / "validation" / "cases" / "ucs_20x40.yaml").string() +
          "\ndatasets:\n  s: {file: " + (lab / "xu2024_sandstone_strength.csv").string() +
          "}\n  f: {file: fatigue.csv}\n  k: {file: curve.csv}\ncalibrate_on: {strength: {dataset: s}}\n"
          "predict: {creep: [{dataset: f}, {dataset: k}]}\n"
          "calibration: {seeds: [9], free: [[dem.bond_tensile_strength, dem.bond_shear_strength]],\n"
          "              optimizer: {max_evaluations: 1}}\n"
          "fem_fit: {max_evaluations: 20}\ntolerances: {ucs: 0.1}\n");
  const fs::path out = dir / "v";
  const auto r = run_command(validate(dir / "suite.yaml", out));
  ASSERT_EQ(r.status, 0) << r.output;
  const char *script = R"PY(
import json, os, sys
out = sys.argv[1]
v = json.load(open(os.path.join(out, 'validation.json')))
rows = {(c['quantity'], c['test']): c for c in v['checks']}
tf = rows[('time to failure', 'sf90 (90% UCS)')]
run = json.load(open(os.path.join(out, 'runs', 'sf90', 'summary.json')))
assert run['status'] == 'failed', run['status']
assert abs(tf['dem'] / run['time_to_failure_s'] - 1) < 1e-9 and tf['lab'] == 2000, tf
ro = rows[('no failure by', 'sf40 (40% UCS)')]
assert ro['lab'] == 86400 and ro['dem_pass'] is True and ro['status'] in ('pass', 'fail'), ro
held = json.load(open(os.path.join(out, 'runs', 'sf40', 'summary.json')))
assert held['status'] != 'failed', held['status']
c30 = [c for c in v['creep'] if c['test'] == 'c30'][0]
lab = c30['lab']
assert abs(lab['min_axial_rate'] / 1.111e-8 - 1) < 0.05, lab
assert abs(lab['time_to_failure'] / 99900 - 1) < 1e-6 and lab['no_failure_by'] is None, lab
assert abs(lab['time_of_minimum'] / 99900 - 0.1) < 0.05, lab
assert abs(c30['sigma1'] - 30e6) < 1e3 and c30['dem'] is not None, c30
pts = v['static_fatigue']
assert sorted((p['test'], p['failed']) for p in pts) == [('sf40', False), ('sf90', True)], pts
print('ok')
)PY";
  testing::write_text(dir / "check.py", script);
  const auto c =
      run_command(std::string(testing::system_python()) + " " + quoted(dir / "check.py") + " " + quoted(out));
  EXPECT_EQ(c.status, 0) << c.output;
  EXPECT_NE(c.output.find("ok"), std::string::npos) << c.output;
}

// Each bad suite names the file, the line and the key, exits 2 and writes nothing.
TEST(coupling_Validate, BadSuitesNameTheKeyAndWriteNothing) {
  ScratchDir dir;
  const fs::path lab = testing::source_dir() / "validation" / "data" / "lab";
  const fs::path base = testing::source_dir() / "validation" / "cases" / "ucs_20x40.yaml";
  const auto suite = [&](const std::string &datasets, const std::string &rest) {
    return "name: bad\nbase_case: " + base.string() + "\ndatasets:\n" + datasets +
           "calibration: {seeds: [7], free: [[dem.bond_tensile_strength, dem.bond_shear_strength]]}\n" + rest;
  };
  const std::string strength = "  s: {file: " + (lab / "xu2024_sandstone_strength.csv").string() + "}\n";
  const std::string creep =
      "  c: {file: " + (lab / "xu2024_sandstone_dem_creep_summary.csv").string() + "}\n";
  const std::string berea =
      "  b: {file: " + (lab / "berea_sandstone_triaxial_bernabe_brace1990.csv").string() +
      ", kind: strength, columns: {sigma3: sig3_eff_MPa, sigma1_peak: sig1_eff_MPa}}\n";
  struct Bad {
    std::string text, expect;
  };
  const std::vector<Bad> bad = {
      {suite(strength, "calibrate_on: {strength: {dataset: s}}\ntolerance: {ucs: 0.1}\n"),
       "bad.yaml:7: tolerance: unknown key (did you mean 'tolerances'?)"},
      {suite(strength, "calibrate_on: {strength: {dataset: t}}\n"),
       "calibrate_on.strength.dataset: 't' is not a dataset"},
      {suite(strength + creep, "calibrate_on: {strength: {dataset: c}}\n"),
       "calibrate_on.strength.dataset: 'c' holds creep_summary data, not strength tests"},
      {suite(strength + creep,
             "calibrate_on: {strength: {dataset: s}, creep: {dataset: c, tests: [creep_75]}}\n"),
       "calibrate_on.creep.tests[0]: 'creep_75' is not a test"},
      {suite(strength, "predict: {strength: {dataset: s}}\n"), "calibrate_on: is required"},
      {suite(strength, "calibrate_on: {strength: {dataset: s}}\ntolerances: {creep_rate_factor: 0.5}\n"),
       "tolerances.creep_rate_factor: a factor must be > 1"},
      {suite(berea, "calibrate_on: {strength: {dataset: b, sigma3_max: 5 MPa}}\n"),
       "calibrate_on.strength: selects no strength test"},
      {suite("  b: {file: " + (lab / "berea_sandstone_triaxial_bernabe_brace1990.csv").string() +
                 ", kind: strength, columns: {sigma3: sig3_MPa}}\n",
             "calibrate_on: {strength: {dataset: b}}\n"),
       "berea_sandstone_triaxial_bernabe_brace1990.csv"},
      {suite("  s: {file: no_such.csv}\n", "calibrate_on: {strength: {dataset: s}}\n"), "datasets.s.file"},
  };
  for (const auto &b : bad) {
    testing::write_text(dir / "bad.yaml", b.text);
    const fs::path out = dir / "out";
    const auto r = run_command(validate(dir / "bad.yaml", out));
    EXPECT_EQ(r.status, 2) << b.text << r.output;
    EXPECT_NE(r.output.find(b.expect), std::string::npos) << b.text << r.output;
    EXPECT_FALSE(fs::exists(out)) << b.text;
  }
}

// The report page alone, from a fixture that exercises every figure and every status; bad input to it is
// exit 2 and leaves no page.
TEST(coupling_Validate, ReportPageFromAFixture) {
  ScratchDir dir;
  fs::create_directories(dir / "v");
  fs::copy_file(testing::data_dir() / "validation_fixture.json", dir / "v" / "validation.json");
  const fs::path script = testing::source_dir() / "report" / "validation.py";
  const std::string py = std::string(testing::system_python()) + " " + quoted(script) + " ";
  auto r = run_command(py + quoted(dir / "v") + " --out " + quoted(dir / "page"));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string page = testing::read_text(dir / "page" / "index.html");
  for (const char *s : {"strength_envelope.png", "creep_rate_vs_stress.png", "time_to_failure_vs_stress.png",
                        "static_fatigue.png", "not reached", "not run"})
    EXPECT_NE(page.find(s), std::string::npos) << s;
  testing::write_text(dir / "bad" / "validation.json", "{\"suite\": \"x\", ");
  r = run_command(py + quoted(dir / "bad") + " --out " + quoted(dir / "bad_page"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error:"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad_page"));
}

}  // namespace
}  // namespace rockcreep::coupling
