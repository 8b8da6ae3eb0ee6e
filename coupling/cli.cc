#include "coupling/cli.h"

#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "coupling/calibrate.h"
#include "coupling/case.h"
#include "coupling/estimate.h"
#include "coupling/pillar.h"
#ifdef ROCKCREEP_HAVE_FEM
#include "coupling/fit_fem.h"
#include "fem/run.h"
#endif
#include "coupling/packing.h"
#include "coupling/pair.h"
#include "coupling/report.h"
#include "coupling/study.h"
#include "coupling/study_mpi.h"
#include "coupling/units.h"
#include "coupling/validate.h"
#include "coupling/version.h"
#include "dem/run.h"
#include "validation/csv.h"

namespace rockcreep::coupling {

std::atomic<bool> &stop_flag() {
  static std::atomic<bool> flag{false};
  return flag;
}

namespace {

static_assert(std::atomic<bool>::is_always_lock_free, "the stop flag is set from a signal handler");

extern "C" void on_stop_signal(int sig) {
  stop_flag().store(true);
  std::signal(sig, SIG_DFL);  // a second signal ends the process at once
}

const char *const kMainHelp =
    "usage: rockcreep <command> [options]\n"
    "\n"
    "Brittle creep of rock: bonded-particle DEM (PSC) and viscoplastic-damage FEM, driven by one case file.\n"
    "\n"
    "commands:\n"
    "  run <case.yaml> --out DIR    run the case, write a run folder (--resume continues a stopped one)\n"
    "  check <case.yaml>...         validate cases, print them resolved (every default, SI units)\n"
    "  pack <case.yaml> --out FILE  export the DEM packing (.csv or .h5)\n"
    "  calibrate <targets.yaml> --out MATERIAL.yaml\n"
    "                               fit DEM micro-parameters (and PSC values) to lab targets\n"
    "  report <runs-dir> --out DIR  figures and tables after the seed's from run folders\n"
    "  study <study.yaml> --out DIR run a study's cases, N at a time (skips complete ones)\n"
    "  pair <case.yaml> --out DIR   run the DEM and the FEM on the case and compare them\n"
    "  fit-fem RUN... --out MATERIAL.yaml [--predict RUN...]\n"
    "                               fit the FEM law to DEM run folders, predict held-out runs\n"
    "  validate <suite.yaml> --out DIR\n"
    "                               calibrate on lab data, predict the rest with both engines, check\n"
    "  case-keys                    print every case, material and study key (Markdown)\n"
    "\n"
    "options:\n"
    "  -h, --help                   this help; `rockcreep <command> --help` for one command\n"
    "  --version                    print the version\n"
    "\n"
    "exit status: 0 success, 2 bad input (nothing written), 1 runtime failure or stopped\n";

const char *const kRunHelp =
    "usage: rockcreep run <case.yaml> --out DIR [--engine dem|fem|both] [--threads N] [--force]\n"
    "                    [--max-wall-time T] [--resume] [--specimens STORE]\n"
    "\n"
    "Runs the case and writes DIR/: case.yaml (resolved), histories.h5, cracks.h5, snapshots.h5 +\n"
    "snapshots.xmf (ParaView), summary.json, run.log. Files appear under their final names only when\n"
    "complete. SIGINT/SIGTERM stop the run cleanly (a second signal kills it), exit status 1.\n"
    "\n"
    "A DEM run keeps DIR/checkpoint.bin: at every stage start, every dem.solver.checkpoint_interval\n"
    "(default 120 s) of wall time inside a hold, and when it stops. `--resume` continues a stopped (or\n"
    "killed) run from it and rewrites the folder whole, as if the run had never stopped; a run stopped\n"
    "inside a ramp restarts that ramp. The checkpoint is removed when the run ends. The DEM runs in one\n"
    "process (threads); under mpirun only a case with the FEM runs (rank 0 writes DIR). A case that runs\n"
    "the FEM alone keeps DIR/checkpoint.bin too (every fem.solver.checkpoint_interval, default 120 s, and\n"
    "when it stops); `--resume` on as many MPI ranks continues it bit for bit.\n"
    "\n"
    "options:\n"
    "  --out DIR          output folder (created; must not exist or be empty)\n"
    "  --engine E         dem, fem or both (default: the case's `engine`)\n"
    "  --threads N        DEM threads (overrides dem.solver.threads; 0 = automatic)\n"
    "  --force            write into a non-empty DIR (a fresh run: any checkpoint there is removed)\n"
    "  --max-wall-time T  stop after T of wall time (seconds, or `30 min`, `2 h`; overrides\n"
    "                     dem.solver.max_wall_time for this session; DIR/case.yaml keeps the case's\n"
    "                     own limit), with a checkpoint to resume from (the FEM part of an\n"
    "                     `engine: both` case: where it is, without one)\n"
    "  --resume           continue the run in DIR from its checkpoint (same case; --threads and\n"
    "                     --max-wall-time may differ)\n"
    "  --specimens STORE  the specimen store (a folder): take the bonded specimen (genesis, bonds,\n"
    "                     relaxation) from STORE when it holds one built from the same material,\n"
    "                     specimen, genesis and solver keys by this build, else build it and store it\n";

const char *const kCheckHelp =
    "usage: rockcreep check <case.yaml> [<case.yaml> ...] [--engine dem|fem|both]\n"
    "\n"
    "Reads and validates the case (and asks the engines to validate their part), then prints the\n"
    "resolved case: material inlined, every default filled in, SI values with units. Writes nothing.\n"
    "With several case files each is checked in turn (a bad one does not stop the rest) and each\n"
    "resolved case is printed as its own YAML document ('--- # FILE'); exit status 2 if any is bad,\n"
    "and a last line counts them.\n";

const char *const kPackHelp =
    "usage: rockcreep pack <case.yaml> --out FILE.csv|FILE.h5\n"
    "\n"
    "Generates the case's specimen with the DEM genesis and exports the packing (ball centres and radii,\n"
    "m): CSV with header x_m,y_m,z_m,radius_m, or HDF5 with datasets centers (N x 3) and radii (N).\n";

const char *const kCalibrateHelp =
    "usage: rockcreep calibrate <targets.yaml> --out MATERIAL.yaml [--jobs N] [--force]\n"
    "\n"
    "Adjusts the free DEM micro-parameters of the calibration file until the mean over its packing seeds\n"
    "of the simulated UCS, E, nu and friction angle (and optionally the tensile share of cracks) meet\n"
    "the targets, then (with `creep` targets) fits the PSC parameters to secondary creep rates. Every\n"
    "evaluation is logged (parameters, outputs, residuals). MATERIAL.yaml is the base material with the\n"
    "calibrated values and a `calibration` record (targets, reached values, seeds); it is written only\n"
    "when the calibration ends. The calibration file's keys: coupling/README.md, \"Calibration\".\n"
    "\n"
    "options:\n"
    "  --out FILE   the material file to write (must not exist unless --force)\n"
    "  --jobs N     DEM runs at a time, one thread each (default: optimizer.jobs, 2)\n"
    "  --force      overwrite FILE\n";

const char *const kPairHelp =
    "usage: rockcreep pair <case.yaml> --out DIR [--threads N] [--specimens STORE] [--force]\n"
    "\n"
    "Runs the DEM and the FEM on the same case (specimen, protocol; the material's `dem:` and `fem:`\n"
    "blocks) into DIR/dem and DIR/fem (ordinary run folders), then writes DIR/comparison.json (per hold:\n"
    "t_f ratio, minimum and secondary rate ratios, RMS of the log creep-strain difference over t/t_f,\n"
    "volumetric turning points, the FEM's mean damage against the DEM's broken-bond fraction) and\n"
    "DIR/comparison.png (strains against time for both; damage against t/t_f). coupling/pair.h.\n"
    "\n"
    "options:\n"
    "  --out DIR          the pair's folder (must not exist or be empty unless --force)\n"
    "  --threads N        DEM threads (overrides dem.solver.threads; 0 = automatic)\n"
    "  --specimens STORE  the DEM's specimen store (see rockcreep run --help)\n"
    "  --force            write into a non-empty DIR\n";

const char *const kFitFemHelp =
    "usage: rockcreep fit-fem RUN... --out MATERIAL.yaml [--predict RUN...] [--fit KEYS]\n"
    "                         [--stress-law L] [--damage-law L] [--damage-tolerance T]\n"
    "                         [--max-evaluations N] [--no-3d]\n"
    "                         [--force]\n"
    "\n"
    "Fits the FEM's viscoplastic-damage law (fem/LAW.md) to the hold stages of DEM run folders (several\n"
    "stress levels and confinements at once) on the 0-D material-point driver, with PETSc TAO (POUNDERS):\n"
    "E and nu from the loading ramps, then the creep, dilatancy and damage keys from the axial and lateral\n"
    "creep strains, t_f and the shape of damage growth (bonds broken in the hold as a fraction of those\n"
    "broken before the collapse, against the FEM's damage as a fraction of that at its failure). Every\n"
    "iteration is logged.\n"
    "MATERIAL.yaml is the first run's material with the fitted `fem:` block and a `fem_fit` record: the\n"
    "residuals, each key's standard error and whether the runs determine it, correlations, singular\n"
    "values, t_f and rates of every run against the DEM's, and a 3D cylinder run on the first one.\n"
    "How the fit works: coupling/fit_fem.h.\n"
    "\n"
    "options:\n"
    "  --out FILE           the material file to write (must not exist unless --force)\n"
    "  --predict RUN...     the run folders after it are held out: predicted with the fitted law\n"
    "  --fit KEYS           the fem.* keys to fit, comma-separated (default: creep_rate,\n"
    "                       stress_sensitivity, dilatancy, primary_modulus, primary_viscosity,\n"
    "                       damage_rate, damage_exponent, damage_power; pressure_sensitivity as well\n"
    "                       when a fitted run is confined)\n"
    "  --stress-law L       exponential or power: the creep law's form (default: the run's material's)\n"
    "  --damage-law L       power or exponential: the damage drive's form (default: the run's material's)\n"
    "  --damage-tolerance T the damage-shape residuals' tolerance (default 1; 0 leaves them out)\n"
    "  --max-evaluations N  residual evaluations of the optimiser (default 400)\n"
    "  --no-3d              skip the 3D cylinder check\n"
    "  --force              overwrite FILE\n";

const char *const kReportHelp =
    "usage: rockcreep report <runs-dir> --out REPORT [--force]\n"
    "\n"
    "Reads every DEM run folder in <runs-dir> (a study's --out, or folders made by `rockcreep run`; up\n"
    "to two levels down), sorts each run by what its protocol did (strength test, single-stage creep,\n"
    "triaxial creep, multistage step or loading-unloading, Table 1 PSC scheme) and writes REPORT/:\n"
    "index.html (open it in a browser), figures/*.png after the seed's figures, and tables.json: the\n"
    "headline numbers beside the seed's and the lab's, each finding of the seed checked with a number,\n"
    "and the scatter over packing seeds. Uses /usr/bin/python3 with matplotlib and h5py\n"
    "($ROCKCREEP_PYTHON and $ROCKCREEP_REPORT_SCRIPT override them). REPORT appears only when complete.\n"
    "\n"
    "options:\n"
    "  --out DIR    the report folder (must not exist unless --force)\n"
    "  --force      replace DIR\n";
const char *const kStudyHelp =
    "usage: rockcreep study <study.yaml> --out DIR [-j N] [--quick] [--dry-run] [--specimens STORE]\n"
    "                      [--no-specimen-store]\n"
    "\n"
    "Expands the study (a base case plus what varies: levels, confinements, material overrides, seeds)\n"
    "into named cases and runs them N at a time, each as `rockcreep run` into DIR/<case>/ with\n"
    "max(1, cores/N) DEM threads; the case file it runs from is DIR/cases/<case>.yaml. Cases that give\n"
    "stresses as '0.7 UCS' wait for the study's UCS case (`ucs_case`) and take its ucs_pa as their `ucs`.\n"
    "A case whose folder is complete for the same case is skipped; one with a checkpoint resumes.\n"
    "One progress line per running case and an overall line (done/total, elapsed, estimate left);\n"
    "DIR/study.json gives each case's outcome, wall time, folder and headline results. A failed case\n"
    "does not stop the others. SIGINT/SIGTERM stop the running cases resumably: run the study again.\n"
    "Under `mpirun -np K` rank 0 deals the cases to ranks 1..K-1 (one case each at a time).\n"
    "The study file's keys: coupling/README.md, \"Studies\".\n"
    "\n"
    "options:\n"
    "  --out DIR       output folder (created; a study run again into it goes on where it was)\n"
    "  -j, --jobs N    cases at a time (default 1)\n"
    "  --quick         run the study's quick variant instead (its `quick:` study file)\n"
    "  --dry-run       list the cases and what would happen to each; write nothing\n"
    "  --specimens STORE  the specimen store the cases share (default DIR/specimens): each bonded\n"
    "                  specimen is built once, by the first case that needs it (`rockcreep run --help`);\n"
    "                  give one STORE to several studies to share specimens across them\n"
    "  --no-specimen-store  every case builds its own specimen\n"
    "\n"
    "exit status: 0 every case done, 1 a case failed, was stopped or was not run, 2 bad input\n";

const char *const kValidateHelp =
    "usage: rockcreep validate <suite.yaml> --out DIR [-j N] [--quick]\n"
    "\n"
    "Validates the DEM and the FEM against a user's lab data. The suite names lab data files\n"
    "(validation/data/lab/README.md), a base case (specimen, starting material), the tests to calibrate\n"
    "on and those to predict, and the checks' tolerances. validate calibrates the DEM on the chosen\n"
    "strength (and creep) tests (DIR/calibration.yaml, DIR/material.yaml), runs the DEM on every test\n"
    "(a study in DIR/runs), fits the FEM to the DEM's calibration creep runs (DIR/material_fem.yaml),\n"
    "predicts every test with the FEM's 0-D driver, checks both engines against the lab (Monkman-Grant,\n"
    "time of the minimum rate and the semi-log rate law on every creep set as well), prints the checks\n"
    "table and writes DIR/checks.csv, DIR/checks.md, DIR/validation.json and the report page\n"
    "DIR/report/index.html. Run again into the same DIR, it reuses every step that is done (a stop with\n"
    "SIGINT/SIGTERM loses no finished run). Suite keys: coupling/README.md, \"Validation suites\".\n"
    "\n"
    "options:\n"
    "  --out DIR       output folder (created; run again, it goes on where it stopped)\n"
    "  -j, --jobs N    DEM runs at a time (default: the suite's `jobs`, 2)\n"
    "  --quick         run the suite's quick variant instead (its `quick:` suite file)\n"
    "\n"
    "exit status: 0 every step ran (whatever the checks say; see the status column), 1 stopped or a\n"
    "step failed, 2 bad input\n";

const char *const kCaseKeysHelp =
    "usage: rockcreep case-keys\n"
    "\n"
    "Prints every key of the case file, the material file, the protocol stages and the study file as\n"
    "Markdown tables: type and units, allowed range, default, meaning.\n";

struct Command {
  const char *help;
  std::vector<std::string> value_options;  // take a value
  std::vector<std::string> flag_options;
  std::size_t positionals;
  const char *positional = "the case file";
  bool at_least = false;        // positionals is a minimum
  const char *split = nullptr;  // an option after which the positionals go to Parsed::after_split
};

const std::map<std::string, Command> &commands() {
  static const std::map<std::string, Command> c = {
      {"run",
       {kRunHelp,
        {"--out", "--engine", "--threads", "--max-wall-time", "--specimens"},
        {"--force", "--resume"},
        1}},
      {"check", {kCheckHelp, {"--engine"}, {}, 1, "the case file", true}},
      {"pack", {kPackHelp, {"--out"}, {}, 1}},
      {"calibrate", {kCalibrateHelp, {"--out", "--jobs"}, {"--force"}, 1}},
      {"report", {kReportHelp, {"--out"}, {"--force"}, 1, "the runs folder"}},
      {"study",
       {kStudyHelp,
        {"--out", "-j", "--jobs", "--specimens"},
        {"--quick", "--dry-run", "--no-specimen-store"},
        1,
        "the study file"}},
      {"case-keys", {kCaseKeysHelp, {}, {}, 0}},
      {"validate", {kValidateHelp, {"--out", "-j", "--jobs"}, {"--quick"}, 1, "the suite file"}},
      {"pair", {kPairHelp, {"--out", "--threads", "--specimens"}, {"--force"}, 1}},
      {"fit-fem",
       {kFitFemHelp,
        {"--out", "--fit", "--max-evaluations", "--stress-law", "--damage-law", "--damage-tolerance"},
        {"--force", "--no-3d", "--predict"},
        1,
        "DEM run folders",
        true,
        "--predict"}},
  };
  return c;
}

struct Parsed {
  std::vector<std::string> positionals;
  std::vector<std::string> after_split;  // positionals after Command::split
  std::map<std::string, std::string> values;
  std::map<std::string, bool> flags;
  bool help = false;
};

Parsed parse_args(const std::string &name, const Command &cmd, const std::vector<std::string> &args) {
  Parsed p;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string &a = args[i];
    if (a == "-h" || a == "--help") {
      p.help = true;
      continue;
    }
    if (a.size() > 1 && a[0] == '-') {
      std::string opt = a, value;
      const bool inline_value = a.find('=') != std::string::npos;
      if (inline_value) {
        opt = a.substr(0, a.find('='));
        value = a.substr(a.find('=') + 1);
      }
      const auto &vo = cmd.value_options;
      const auto &fo = cmd.flag_options;
      if (std::find(vo.begin(), vo.end(), opt) != vo.end()) {
        if (!inline_value) {
          if (i + 1 >= args.size())
            throw UsageError(opt + ": needs a value (see rockcreep " + name + " --help)");
          value = args[++i];
        }
        // One value per option: a second one used to replace the first silently (-j and --jobs are one).
        const std::string same = opt == "-j" ? "--jobs" : opt == "--jobs" ? "-j" : opt;
        for (const std::string &o : {opt, same})
          if (p.values.count(o))
            throw UsageError(opt + ": given twice ('" + p.values.at(o) + "' and '" + value +
                             "'); see rockcreep " + name + " --help");
        p.values[opt] = value;
      } else if (std::find(fo.begin(), fo.end(), opt) != fo.end() && !inline_value) {
        p.flags[opt] = true;
      } else {
        std::vector<std::string> all = vo;
        all.insert(all.end(), fo.begin(), fo.end());
        const std::string near = nearest(opt, all);
        throw UsageError("unknown option '" + opt + "' for '" + name + "'" +
                         (near.empty() ? "" : " (did you mean '" + near + "'?)") + "; see rockcreep " + name +
                         " --help");
      }
      continue;
    }
    (cmd.split && p.flags.count(cmd.split) ? p.after_split : p.positionals).push_back(a);
  }
  if (cmd.split && p.flags.count(cmd.split) && p.after_split.empty() && !p.help)
    throw UsageError(std::string(cmd.split) + ": name at least one run folder after it; see rockcreep " +
                     name + " --help");
  if (!p.help && cmd.at_least && p.positionals.size() < cmd.positionals) {
    throw UsageError(name + ": expected at least " + std::to_string(cmd.positionals) + " argument" +
                     (cmd.positionals == 1 ? std::string(" (") + cmd.positional + ")" : std::string("s")) +
                     "; see rockcreep " + name + " --help");
  }
  if (!p.help && !cmd.at_least && p.positionals.size() != cmd.positionals) {
    throw UsageError(name + ": expected " + std::to_string(cmd.positionals) + " argument" +
                     (cmd.positionals == 1 ? std::string(" (") + cmd.positional + ")" : std::string("s")) +
                     ", got " + std::to_string(p.positionals.size()) + "; see rockcreep " + name + " --help");
  }
  return p;
}

Engine parse_engine(const std::string &s) {
  if (s == "dem") return Engine::Dem;
  if (s == "fem") return Engine::Fem;
  if (s == "both") return Engine::Both;
  throw UsageError("--engine: '" + s + "' is not an engine; one of: dem, fem, both");
}

int parse_threads(const std::string &s) {
  std::size_t used = 0;
  int n = -1;
  try {
    n = std::stoi(s, &used);
  } catch (const std::exception &) {
    used = 0;
  }
  if (used != s.size() || s.empty() || n < 0)
    throw UsageError("--threads: expected an integer >= 0, got '" + s + "'");
  return n;
}

// Seconds, or a time with a unit ("30 min", "2 h").
double parse_wall_time(const std::string &s) {
  double t = -1;
  try {
    std::size_t used = 0;
    t = std::stod(s, &used);
    if (used != s.size()) t = parse_quantity(s, Dimension::Time).value;
  } catch (const std::exception &) {
    t = -1;
  }
  if (!(t > 0) || !std::isfinite(t))
    throw UsageError("--max-wall-time: expected a time > 0 (seconds, or e.g. `30 min`, `2 h`), got '" + s +
                     "'");
  return t;
}

Case load_with_overrides(const Parsed &p) {
  Case c = load_case(p.positionals.at(0));
  if (p.values.count("--engine")) c.engine = parse_engine(p.values.at("--engine"));
  if (p.values.count("--threads")) c.dem.solver.threads = parse_threads(p.values.at("--threads"));
  return c;
}

// The FEM's checks of a structure's configuration (fem::StructureConfig or, for a pillar, fem::Config).
template <class Config>
void check_structure_config(const Config &config, std::ostream &err) {
#ifdef ROCKCREEP_HAVE_FEM
  (void)err;
  try {
    fem::validate(config);
  } catch (const fem::ConfigError &x) {
    throw EngineConfigError(std::string("fem: ") + x.what());
  }
#else
  (void)config;
  err << "rockcreep: note: built without the FEM; the structure was checked against the schema only\n";
#endif
}

// A case with `structure:` (coupling/estimate.h): checked by the schema and the FEM's structure checks.
int check_estimate(const Parsed &p, std::ostream &out, std::ostream &err) {
  const Estimate e = load_estimate(p.positionals.at(0));
  check_structure_config(e.config, err);
  const fem::StressTensor &s = e.config.in_situ;
  if (e.type == "mesh") {
    out << "structure: mesh " << e.config.file_mesh.file << " (" << e.mesh_info.dimension << "D, "
        << e.mesh_info.cells << " cells, " << e.config.file_mesh.boundaries.size()
        << " boundary ids with roles, " << e.config.file_mesh.points.size() << " points), axis " << e.axis;
    for (std::size_t k = 0; k < e.mesh_info.points.size(); ++k) {
      const auto &pt = e.mesh_info.points[k];
      out << "\npoint " << e.config.file_mesh.points[k].name << ": vertex (" << pt.at[0] << ", " << pt.at[1];
      if (e.mesh_info.dimension == 3) out << ", " << pt.at[2];
      out << "), normal out of the rock (" << pt.normal[0] << ", " << pt.normal[1];
      if (e.mesh_info.dimension == 3) out << ", " << pt.normal[2];
      out << ")";
    }
  } else {
    out << "structure: " << e.type << ", radius " << e.config.mesh.radius << " m, disc "
        << e.config.mesh.outer_radius << " m, axis " << e.axis;
  }
  out << "\nsection stress (MPa, compression positive): xx " << -s.xx / 1e6 << ", yy " << -s.yy / 1e6
      << ", zz " << -s.zz / 1e6 << ", xy " << -s.xy / 1e6 << ", xz " << -s.xz / 1e6 << ", yz " << -s.yz / 1e6
      << "\n";
  err << "rockcreep: " << p.positionals.at(0) << ": ok (" << e.config.protocol.size() << " stages, structure "
      << e.type << ")\n";
  return 0;
}

// A pillar case (coupling/pillar.h): checked by the schema and the FEM's checks.
int check_pillar(const Parsed &p, std::ostream &out, std::ostream &err) {
  const PillarEstimate e = load_pillar(p.positionals.at(0));
  check_structure_config(e.config, err);
  std::ostringstream friction;
  friction << "platen friction " << e.friction;
  out << "structure: pillar, " << e.shape << ", " << e.width << " x " << e.height << " m (width / height "
      << e.width / e.height << "), " << (e.bonded ? "bonded ends" : friction.str()) << "\npillar stress "
      << e.pillar_stress / 1e6 << " MPa (" << e.pillar_stress / e.config.material.reference_ucs
      << " of the reference UCS)\n";
  err << "rockcreep: " << p.positionals.at(0) << ": ok (" << e.stage_names.size()
      << " stages, structure pillar)\n";
  return 0;
}

int cmd_check(const Parsed &p, std::ostream &out, std::ostream &err, const CliEnvironment &env) {
  if (is_pillar_file(p.positionals.at(0))) return check_pillar(p, out, err);
  if (is_estimate_file(p.positionals.at(0))) return check_estimate(p, out, err);
  Case c = load_with_overrides(p);
  Engines engines = env.engines;
  if (runs_fem(c.engine) && !engines.fem_validate) {
    err << "rockcreep: note: built without the FEM; the fem part was checked against the schema only\n";
    engines.fem_validate = [](const fem::Config &) {};
    engines.fem_run = [](const fem::Config &, fem::Observer &) { return fem::Result{}; };
  }
  validate_case(c, engines);
  out << resolved_yaml(c);
  err << "rockcreep: " << c.file.string() << ": ok (" << c.stages.size() << " stages, engine "
      << to_string(c.engine) << ")\n";
  return 0;
}

// `check` with several case files: each is checked as `check FILE` alone would be (its errors printed and
// counted, the next one checked), its resolved case printed as a YAML document of its own.
int check_several(const Parsed &p, std::ostream &out, std::ostream &err, const CliEnvironment &env) {
  int bad = 0;
  for (const std::string &file : p.positionals) {
    std::vector<std::string> args{"rockcreep", "check", file};
    for (const auto &[opt, value] : p.values) args.insert(args.end(), {opt, value});
    out << "--- # " << file << "\n";
    if (run_cli(args, out, err, env) != 0) ++bad;
  }
  err << "rockcreep: check: " << p.positionals.size() - bad << " of " << p.positionals.size()
      << " case files ok";
  if (bad > 0) err << ", " << bad << " bad";
  err << "\n";
  return bad > 0 ? 2 : 0;
}

// SIGINT/SIGTERM set stop_flag() while it lives (when the environment asks for handlers); the defaults
// come back when it goes, also on an exception.
class StopSignals {
 public:
  explicit StopSignals(bool install) : installed_(install) {
    stop_flag().store(false);
    if (!installed_) return;
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
  }
  ~StopSignals() {
    if (!installed_) return;
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
  StopSignals(const StopSignals &) = delete;
  StopSignals &operator=(const StopSignals &) = delete;

 private:
  bool installed_;
};

int cmd_run(const Parsed &p, std::ostream &err, const CliEnvironment &env) {
  if (is_estimate_file(p.positionals.at(0))) {
    const bool pillar = is_pillar_file(p.positionals.at(0));
    const Estimate e = pillar ? Estimate{} : load_estimate(p.positionals.at(0));
    const PillarEstimate pe = pillar ? load_pillar(p.positionals.at(0)) : PillarEstimate{};
    if (!p.values.count("--out")) throw UsageError("run: --out DIR is required (see rockcreep run --help)");
    if (p.flags.count("--resume"))
      throw UsageError("run: a structure run has no checkpoint to resume from yet; rerun it with --force");
    EstimateOptions opts;
    opts.out = p.values.at("--out");
    opts.overwrite = p.flags.count("--force") > 0;
    if (p.values.count("--max-wall-time"))
      opts.max_wall_time = parse_wall_time(p.values.at("--max-wall-time"));
    opts.progress = [&err](const std::string &m) { err << "rockcreep: " << m << "\n" << std::flush; };
    opts.stop = &stop_flag();
    const StopSignals signals(env.install_signal_handlers);
    return pillar ? run_pillar(pe, opts) : run_estimate(e, opts);
  }
  Case c = load_with_overrides(p);
  if (!p.values.count("--out")) throw UsageError("run: --out DIR is required (see rockcreep run --help)");
  // Under mpirun only the FEM spreads over ranks. A DEM-only run on several ranks would be several runs
  // into one folder; it is refused on every rank (rank 0 says why) before anything is written.
  if (started_by_mpirun() && !runs_fem(c.engine)) {
    if (mpirun_rank() != 0) return 2;
    throw UsageError(
        "run: the DEM runs in one process, on threads (--threads N), not on MPI ranks: run this case without "
        "mpirun (under mpirun, `rockcreep run` spreads the FEM over the ranks, and `rockcreep study` deals "
        "cases to them)");
  }
  RunOptions opts;
  opts.out = p.values.at("--out");
  if (p.values.count("--max-wall-time")) opts.max_wall_time = parse_wall_time(p.values.at("--max-wall-time"));
  opts.overwrite = p.flags.count("--force") > 0;
  opts.resume = p.flags.count("--resume") > 0;
  if (p.values.count("--specimens")) opts.specimens = p.values.at("--specimens");
  opts.progress = [&err](const std::string &m) { err << "rockcreep: " << m << "\n" << std::flush; };
  opts.stop = &stop_flag();
  RunOutcome outcome;
  {
    const StopSignals signals(env.install_signal_handlers);
    outcome = run_case(c, env.engines, opts);
  }
  if (outcome.exit_status != 0) {
    err << "rockcreep: run " << outcome.summary.status
        << (outcome.summary.error.empty() ? "" : ": " + outcome.summary.error) << " (see "
        << opts.out.string() << "/run.log)\n";
    if (!outcome.resume_command.empty()) err << "rockcreep: resume with: " << outcome.resume_command << "\n";
  }
  return outcome.exit_status;
}

int cmd_pack(const Parsed &p, std::ostream &err, const CliEnvironment &env) {
  Case c = load_with_overrides(p);
  // Under mpirun every rank would build the same packing into the same file; refused on every rank
  // before anything is written (rank 0 says why).
  if (started_by_mpirun()) {
    if (mpirun_rank() != 0) return 2;
    throw UsageError("pack: genesis runs in one process, on threads (--threads N): run it without mpirun");
  }
  if (!p.values.count("--out")) throw UsageError("pack: --out FILE is required (see rockcreep pack --help)");
  export_packing(c, env.engines, p.values.at("--out"), [&err](const std::string &m) {
    err << "rockcreep: " << m << "\n" << std::flush;
  });
  return 0;
}

int cmd_calibrate(const Parsed &p, std::ostream &err, const CliEnvironment &env) {
  const CalibrationSpec spec = load_calibration(p.positionals.at(0));
  if (!p.values.count("--out"))
    throw UsageError("calibrate: --out MATERIAL.yaml is required (see rockcreep calibrate --help)");
  CalibrateOptions opts;
  opts.out = p.values.at("--out");
  if (std::filesystem::exists(opts.out) && !p.flags.count("--force"))
    throw UsageError("calibrate: " + opts.out.string() + " exists (use --force to overwrite it)");
  const auto parent = opts.out.parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw UsageError("calibrate: the folder of --out, " + parent.string() + ", does not exist");
  if (p.values.count("--jobs")) {
    opts.jobs = parse_threads(p.values.at("--jobs"));
    if (opts.jobs < 1) throw UsageError("--jobs: expected an integer >= 1");
  }
  opts.log = [&err](const std::string &m) { err << "rockcreep: " << m << "\n" << std::flush; };
  opts.stop = &stop_flag();
  CalibrationResult r;
  {
    const StopSignals signals(env.install_signal_handlers);
    r = calibrate(spec, opts);
  }
  err << "rockcreep: wrote " << opts.out.string() << " ("
      << (!r.strength_fitted ? "strength not fitted"
          : r.strength_met   ? "strength targets met"
                             : "strength targets NOT met")
      << (r.creep ? (r.creep_met ? ", creep targets met" : ", creep targets NOT met") : "") << ", "
      << r.evaluations << " evaluations, " << static_cast<long long>(r.wall_time) << " s)\n";
  return 0;
}

int cmd_pair(const Parsed &p, std::ostream &err, const CliEnvironment &env) {
  Case c = load_with_overrides(p);
  if (!p.values.count("--out")) throw UsageError("pair: --out DIR is required (see rockcreep pair --help)");
  PairOptions opts;
  opts.out = p.values.at("--out");
  opts.overwrite = p.flags.count("--force") > 0;
  if (p.values.count("--specimens")) opts.specimens = p.values.at("--specimens");
  opts.progress = [&err](const std::string &m) { err << "rockcreep: " << m << "\n" << std::flush; };
  opts.stop = &stop_flag();
  PairOutcome outcome;
  {
    const StopSignals signals(env.install_signal_handlers);
    outcome = run_pair(c, env.engines, opts);
  }
  for (const PairedHold &h : outcome.holds) {
    const auto &x = h.comparison;
    char line[400];
    std::snprintf(line, sizeof line,
                  "rockcreep: pair: %s: t_f DEM %.4g s, FEM %.4g s; min axial rate DEM %.3g, FEM %.3g 1/s; "
                  "RMS ln creep strain %.3f axial, %.3f lateral\n",
                  h.name.c_str(), x.t_f_a, x.t_f_b, x.rates_a.min_axial, x.rates_b.min_axial, x.rms_log_axial,
                  x.rms_log_lateral);
    err << line;
  }
  return outcome.exit_status;
}

int cmd_fit_fem(const Parsed &p, std::ostream &err) {
#ifdef ROCKCREEP_HAVE_FEM
  if (!p.values.count("--out"))
    throw UsageError("fit-fem: --out MATERIAL.yaml is required (see rockcreep fit-fem --help)");
  FitFemOptions opts;
  opts.out = p.values.at("--out");
  if (std::filesystem::exists(opts.out) && !p.flags.count("--force"))
    throw UsageError("fit-fem: " + opts.out.string() + " exists (use --force to overwrite it)");
  const auto parent = opts.out.parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw UsageError("fit-fem: the folder of --out, " + parent.string() + ", does not exist");
  for (const auto &r : p.positionals) opts.runs.push_back(r);
  for (const auto &r : p.after_split) opts.predict.push_back(r);
  if (p.values.count("--fit")) {
    std::stringstream keys(p.values.at("--fit"));
    std::string k;
    while (std::getline(keys, k, ',')) {
      if (k.empty()) continue;
      opts.parameters.push_back(k.rfind("fem.", 0) == 0 ? k : "fem." + k);
    }
    if (opts.parameters.empty()) throw UsageError("--fit: expected comma-separated fem.* keys");
  }
  if (p.values.count("--max-evaluations")) {
    const std::string &v = p.values.at("--max-evaluations");
    std::size_t used = 0;
    try {
      opts.max_evaluations = std::stoi(v, &used);
    } catch (const std::exception &) {
      used = 0;
    }
    if (used != v.size() || v.empty() || opts.max_evaluations < 10)
      throw UsageError("--max-evaluations: expected an integer >= 10, got '" + v + "'");
  }
  opts.confirm_3d = !p.flags.count("--no-3d");
  if (p.values.count("--stress-law")) opts.stress_law = p.values.at("--stress-law");
  if (p.values.count("--damage-law")) opts.damage_law = p.values.at("--damage-law");
  if (p.values.count("--damage-tolerance")) {
    const std::string &v = p.values.at("--damage-tolerance");
    std::size_t used = 0;
    try {
      opts.damage_tolerance = std::stod(v, &used);
    } catch (const std::exception &) {
      used = 0;
    }
    if (used != v.size() || v.empty() || !(opts.damage_tolerance >= 0) ||
        !std::isfinite(opts.damage_tolerance))
      throw UsageError("--damage-tolerance: expected a number >= 0 (0: no damage residuals), got '" + v +
                       "'");
  }
  opts.log = [&err](const std::string &m) { err << "rockcreep: " << m << "\n" << std::flush; };
  fit_fem(opts);
  return 0;
#else
  (void)p;
  (void)err;
  throw UsageError(
      "fit-fem needs the FEM, but this rockcreep was built without it (configure with "
      "-DROCKCREEP_WITH_FEM=ON)");
#endif
}

int cmd_validate(const Parsed &p, std::ostream &out, std::ostream &err, const CliEnvironment &env) {
  ValidationSuite suite = load_suite(p.positionals.at(0));
  const bool quick = p.flags.count("--quick") > 0;
  if (quick) {
    if (suite.quick.empty())
      throw UsageError("--quick: " + suite.file.string() + " names no quick variant (its `quick:` key)");
    suite = load_suite(suite.quick);
  }
  if (!p.values.count("--out"))
    throw UsageError("validate: --out DIR is required (see rockcreep validate --help)");
  ValidateOptions opts;
  opts.out = p.values.at("--out");
  opts.quick = quick;
  for (const char *j : {"-j", "--jobs"}) {
    if (!p.values.count(j)) continue;
    opts.jobs = parse_threads(p.values.at(j));
    if (opts.jobs < 1) throw UsageError(std::string(j) + ": expected an integer >= 1");
  }
  opts.exe = std::filesystem::read_symlink("/proc/self/exe");
  opts.log = [&err](const std::string &m) { err << "rockcreep: " << m << "\n" << std::flush; };
  opts.study_log = &err;
  opts.stop = &stop_flag();
  ValidationOutcome r;
  {
    const StopSignals signals(env.install_signal_handlers);
    r = validate(suite, opts);
  }
  out << checks_table(r.checks);
  err << "rockcreep: validate: " << r.checks.size() << " checks: " << r.passed << " pass, " << r.failed
      << " fail, " << r.not_reached << " not reached, " << r.not_run << " not run; within tolerance: DEM "
      << r.dem_passed << " of " << r.dem_checked << ", FEM " << r.fem_passed << " of " << r.fem_checked
      << " (" << opts.out.string() << "/checks.csv, " << opts.out.string() << "/report/index.html)\n";
  return r.exit_status;
}

int cmd_report(const Parsed &p) {
  if (!p.values.count("--out"))
    throw UsageError("report: --out DIR is required (see rockcreep report --help)");
  try {
    return make_report(p.positionals.at(0), p.values.at("--out"), p.flags.count("--force") > 0);
  } catch (const std::invalid_argument &e) {
    throw UsageError(e.what());
  }
}

int cmd_study(const Parsed &p, std::ostream &out, std::ostream &err, const CliEnvironment &env) {
  Study study = load_study(p.positionals.at(0));
  const bool quick = p.flags.count("--quick") > 0;
  if (quick) {
    if (study.quick.empty())
      throw UsageError("--quick: " + study.file.string() + " names no quick variant (its `quick:` key)");
    study = load_study(study.quick);
  }
  StudyOptions opts;
  opts.dry_run = p.flags.count("--dry-run") > 0;
  opts.quick = quick;
  if (p.values.count("--out")) opts.out = p.values.at("--out");
  if (opts.out.empty() && !opts.dry_run)
    throw UsageError("study: --out DIR is required (see rockcreep study --help)");
  std::error_code ec;
  if (!opts.out.empty() && std::filesystem::exists(opts.out, ec) &&
      !std::filesystem::is_directory(opts.out, ec))
    throw UsageError("--out: '" + opts.out.string() + "' is not a folder");
  for (const char *j : {"-j", "--jobs"}) {
    if (!p.values.count(j)) continue;
    opts.jobs = parse_threads(p.values.at(j));
    if (opts.jobs < 1) throw UsageError(std::string(j) + ": expected an integer >= 1");
  }
  if (p.values.count("--specimens") && p.flags.count("--no-specimen-store"))
    throw UsageError("study: --specimens and --no-specimen-store exclude each other");
  if (p.values.count("--specimens"))
    opts.specimens = p.values.at("--specimens");
  else if (!p.flags.count("--no-specimen-store") && !opts.out.empty())
    opts.specimens = opts.out / "specimens";
  opts.stop = &stop_flag();
  opts.log = opts.dry_run ? &out : &err;
  opts.redraw = !opts.dry_run && &err == &std::cerr && ::isatty(STDERR_FILENO);
  opts.launcher = env.study_launcher;
  if (!opts.launcher) opts.launcher = process_launcher(std::filesystem::read_symlink("/proc/self/exe"));
  const StopSignals signals(env.install_signal_handlers && !opts.dry_run);
  if (opts.dry_run && started_by_mpirun() && mpirun_rank() != 0) return 0;  // rank 0 lists the cases
  if (opts.dry_run || !started_by_mpirun()) return run_study(study, opts);
  // Under mpirun: rank 0 runs the study and deals the cases to the other ranks.
  StudyWorld world;
  if (world.rank() != 0) {
    world.serve(&stop_flag());
    return 0;
  }
  opts.ranks = world.size();
  opts.jobs = world.size() - 1;
  opts.launcher = world.dealer();
  return run_study(study, opts);
}

}  // namespace

int run_cli(const std::vector<std::string> &args, std::ostream &out, std::ostream &err,
            const CliEnvironment &env) {
  std::string case_file;
  try {
    if (args.size() < 2) {
      err << kMainHelp;
      return 2;
    }
    const std::string name = args[1];
    if (name == "-h" || name == "--help" || name == "help") {
      out << kMainHelp;
      return 0;
    }
    if (name == "--version" || name == "version") {
      out << "rockcreep " << version() << " (" << build_id() << ")\n";
      return 0;
    }
    auto it = commands().find(name);
    if (it == commands().end()) {
      std::vector<std::string> names;
      for (const auto &[n, c] : commands()) names.push_back(n);
      const std::string near = nearest(name, names);
      throw UsageError("unknown command '" + name + "'" +
                       (near.empty() ? "" : " (did you mean '" + near + "'?)") + "; see rockcreep --help");
    }
    const Parsed p = parse_args(name, it->second, std::vector<std::string>(args.begin() + 2, args.end()));
    if (p.help) {
      out << it->second.help;
      return 0;
    }
    if (!p.positionals.empty()) case_file = p.positionals.front();
    if (name == "check" && p.positionals.size() > 1) return check_several(p, out, err, env);
    if (name == "check") return cmd_check(p, out, err, env);
    if (name == "run") return cmd_run(p, err, env);
    if (name == "pack") return cmd_pack(p, err, env);
    if (name == "calibrate") return cmd_calibrate(p, err, env);
    if (name == "report") return cmd_report(p);
    if (name == "study") return cmd_study(p, out, err, env);
    if (name == "fit-fem") return cmd_fit_fem(p, err);
    if (name == "pair") return cmd_pair(p, err, env);
    if (name == "validate") return cmd_validate(p, out, err, env);
    print_case_keys(out);
    print_study_keys(out);
    print_estimate_keys(out);
    print_pillar_keys(out);
    return 0;
  } catch (const CaseError &e) {
    err << "rockcreep: error: " << e.what() << "\n";
    return 2;
  } catch (const UsageError &e) {
    err << "rockcreep: error: " << e.what() << "\n";
    return 2;
  } catch (const EngineConfigError &e) {
    err << "rockcreep: error: " << case_file << ": " << e.what() << "\n";
    return 2;
  } catch (const dem::ConfigError &e) {
    err << "rockcreep: error: " << case_file << ": dem: " << e.what() << "\n";
    return 2;
  } catch (const validation::CsvError &e) {
    err << "rockcreep: error: " << e.what() << "\n";
    return 2;
  } catch (const PackingError &e) {
    err << "rockcreep: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception &e) {
    err << "rockcreep: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace rockcreep::coupling
