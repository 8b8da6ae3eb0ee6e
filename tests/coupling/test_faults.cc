// Runs under faults, through the real executable: a full disk (exit 1, a clear message, the last
// checkpoint intact), a read-only --out (exit 2, nothing written), a DEM case under mpirun (refused), a
// wall-time limit that does not stay in the folder's case.yaml, kill -9 (every .h5.part file opens in
// h5py; --resume says how to go on), SIGTERM during genesis (prompt), cracks that reach the disk without a
// new crack. The tests that mount a tmpfs need root and skip without it.
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <chrono>
#include <sstream>
#include <thread>

#include "coupling/cli.h"
#include "coupling/runner.h"
#include "dem/checkpoint.h"
#include "test_util.h"

namespace rockcreep::coupling {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::quoted;
using testing::rockcreep_exe;
using testing::run_command;
using testing::ScratchDir;

fs::path creep_case() { return testing::data_dir() / "small_creep.yaml"; }
std::string exe() { return quoted(rockcreep_exe()); }

// A tmpfs of `kib` KiB mounted on `dir` while it lives (mount(2): root only).
class Tmpfs {
 public:
  Tmpfs(const fs::path &dir, int kib) : dir_(dir) {
    fs::create_directories(dir_);
    const std::string size = "size=" + std::to_string(kib) + "k";
    mounted_ = ::mount("tmpfs", dir_.c_str(), "tmpfs", 0, size.c_str()) == 0;
  }
  ~Tmpfs() {
    if (mounted_) ::umount(dir_.c_str());
  }
  Tmpfs(const Tmpfs &) = delete;
  Tmpfs &operator=(const Tmpfs &) = delete;
  bool mounted() const { return mounted_; }
  // Makes the file system read-only (what it holds stays).
  bool make_read_only() {
    return ::mount("tmpfs", dir_.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr) == 0;
  }

 private:
  fs::path dir_;
  bool mounted_ = false;
};

bool has_h5py() {
  return run_command(std::string(testing::system_python()) + " -c 'import h5py'").status == 0;
}

// Opens every *.h5.part file of `dir` with h5py and prints "<name> <group> <rows>" per table (rows of its
// first column) or "<name> <group>" per other group; exits 1 if one does not open.
CommandResult h5py_tables(const fs::path &dir, const ScratchDir &scratch) {
  const char *script =
      "import glob, h5py, os, sys\n"
      "bad = 0\n"
      "for f in sorted(glob.glob(sys.argv[1] + '/*.h5.part')):\n"
      "    try:\n"
      "        h = h5py.File(f, 'r')\n"
      "    except Exception as e:\n"
      "        print(os.path.basename(f), 'does not open:', e); bad = 1; continue\n"
      "    print(os.path.basename(f), 'opens')\n"
      "    for g in h:\n"
      "        cols = list(h[g].attrs.get('columns', []))\n"
      "        print(os.path.basename(f), g, len(h[g][cols[0]]) if cols else '')\n"
      "sys.exit(bad)\n";
  testing::write_text(scratch / "tables.py", script);
  return run_command(std::string(testing::system_python()) + " " + quoted(scratch / "tables.py") + " " +
                     quoted(dir));
}

TEST(coupling_Faults, FullDiskIsExitOneWithTheLastCheckpointIntact) {
  // small_creep into file systems of 32 kB to 400 kB: each size runs out of room in another write
  // (histories, cracks, snapshots, the checkpoint, summary.json, run.log). A file HDF5 could not close used
  // to crash the process in HDF5's exit handler (exit status 139).
  ScratchDir dir;
  {
    Tmpfs probe(dir / "probe", 64);
    if (!probe.mounted()) GTEST_SKIP() << "cannot mount a tmpfs (needs root)";
  }
  int with_checkpoint = 0;
  for (int kib : {32, 48, 64, 128, 200, 250, 300, 400}) {
    const fs::path disk = dir / ("disk" + std::to_string(kib)), out = disk / "run";
    Tmpfs fs_(disk, kib);
    ASSERT_TRUE(fs_.mounted());
    const auto r = run_command(exe() + " run " + quoted(creep_case()) + " --out " + quoted(out));
    EXPECT_EQ(r.status, 1) << kib << " kB:\n" << r.output;
    EXPECT_NE(r.output.find("No space left on device"), std::string::npos) << kib << " kB:\n" << r.output;
    EXPECT_NE(r.output.find("rockcreep: run error: "), std::string::npos) << kib << " kB:\n" << r.output;
    if (!fs::exists(out / kCheckpointFile)) continue;
    // The checkpoint the run left reads back whole, and resumes the run to its end on a disk with room.
    EXPECT_NO_THROW(dem::read_checkpoint(out / kCheckpointFile)) << kib << " kB";
    EXPECT_NE(r.output.find("the last checkpoint stays"), std::string::npos) << r.output;
    if (with_checkpoint++ > 0) continue;
    const fs::path copy = dir / "resumed";
    fs::copy(out, copy);
    const auto resumed =
        run_command(exe() + " run " + quoted(copy / "case.yaml") + " --out " + quoted(copy) + " --resume");
    EXPECT_EQ(resumed.status, 0) << resumed.output;
    EXPECT_TRUE(fs::exists(copy / "summary.json"));
    EXPECT_FALSE(fs::exists(copy / kCheckpointFile));
  }
  EXPECT_GE(with_checkpoint, 1) << "no size left a checkpoint: the resume was not tried";
}

TEST(coupling_Faults, ReadOnlyOutIsBadInputWhetherTheFolderIsNewOrEmpty) {
  // --out on a read-only file system: exit 2 and one error line naming the folder, for a folder to create,
  // an existing empty one (that one used to be exit 1) and a stopped run to resume;
  // `pack` is refused before genesis with the path (it used to end in a raw "filesystem error").
  ScratchDir dir;
  const fs::path ro = dir / "ro";
  Tmpfs tmpfs(ro, 4096);
  if (!tmpfs.mounted()) GTEST_SKIP() << "cannot mount a tmpfs (needs root)";
  fs::create_directories(ro / "empty");
  const std::string c = quoted(creep_case());
  // A run stopped with a checkpoint, to resume once the file system is read-only.
  const auto stopped =
      run_command(exe() + " run " + c + " --out " + quoted(ro / "stopped") + " --max-wall-time 0.3");
  ASSERT_EQ(stopped.status, 1) << stopped.output;
  ASSERT_TRUE(fs::exists(ro / "stopped" / kCheckpointFile));
  ASSERT_TRUE(tmpfs.make_read_only());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"run " + c + " --out " + quoted(ro / "new"), "cannot create the folder '" + (ro / "new").string()},
      {"run " + c + " --out " + quoted(ro / "new/deeper"), "cannot create the folder"},
      {"run " + c + " --out " + quoted(ro / "empty"),
       "cannot write into the folder '" + (ro / "empty").string()},
      {"run " + c + " --out " + quoted(ro / "empty") + " --force", "cannot write into the folder"},
      {"run " + c + " --out " + quoted(ro / "stopped") + " --resume", "cannot write into the folder"},
      {"pack " + c + " --out " + quoted(ro / "p.csv"), "cannot create '" + (ro / "p.csv").string()},
      {"pack " + c + " --out " + quoted(ro / "sub/p.h5"), "cannot create '" + (ro / "sub/p.h5").string()},
  };
  for (const auto &[args, what] : cases) {
    const auto r = run_command(exe() + " " + args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("Read-only file system"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(what), std::string::npos) << what << "\n" << r.output;
    EXPECT_EQ(r.output.find("filesystem error"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("genesis"), std::string::npos) << "refused before genesis: " << r.output;
  }
}

TEST(coupling_Faults, DemRunUnderMpirunIsRefusedOnEveryRank) {
  // A DEM case under `mpirun -np 2` was two runs into one folder: rank 1 found it non-empty and aborted,
  // leaving .part files. Now every rank refuses it before writing anything; rank 0 says why.
  ScratchDir dir;
  const std::string run = exe() + " run " + quoted(creep_case()) + " --out " + quoted(dir / "out");
  const auto rank0 = run_command("OMPI_COMM_WORLD_SIZE=2 OMPI_COMM_WORLD_RANK=0 " + run);
  EXPECT_EQ(rank0.status, 2) << rank0.output;
  EXPECT_NE(rank0.output.find("the DEM runs in one process"), std::string::npos) << rank0.output;
  EXPECT_NE(rank0.output.find("without mpirun"), std::string::npos) << rank0.output;
  const auto rank1 = run_command("OMPI_COMM_WORLD_SIZE=2 OMPI_COMM_WORLD_RANK=1 " + run);
  EXPECT_EQ(rank1.status, 2) << rank1.output;
  EXPECT_EQ(rank1.output, "") << "rank 0 alone reports";
  EXPECT_FALSE(fs::exists(dir / "out"));
  if (run_command("command -v mpirun").status != 0) {
    std::printf("no mpirun: the refusal was checked with the launcher's environment only\n");
    return;
  }
  const auto r = run_command(
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe --bind-to none -np "
      "2 " +
      run);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("the DEM runs in one process"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(coupling_Faults, PackUnderMpirunIsRefusedOnEveryRank) {
  // Both ranks of `mpirun -np 2 rockcreep pack` wrote the same packing file. Now every rank refuses it
  // before genesis; rank 0 says why, and no file is made.
  ScratchDir dir;
  const std::string pack = exe() + " pack " + quoted(creep_case()) + " --out " + quoted(dir / "p.csv");
  const auto rank0 = run_command("OMPI_COMM_WORLD_SIZE=2 OMPI_COMM_WORLD_RANK=0 " + pack);
  EXPECT_EQ(rank0.status, 2) << rank0.output;
  EXPECT_NE(rank0.output.find("run it without mpirun"), std::string::npos) << rank0.output;
  const auto rank1 = run_command("OMPI_COMM_WORLD_SIZE=2 OMPI_COMM_WORLD_RANK=1 " + pack);
  EXPECT_EQ(rank1.status, 2) << rank1.output;
  EXPECT_EQ(rank1.output, "") << "rank 0 alone reports";
  EXPECT_FALSE(fs::exists(dir / "p.csv"));
  // Without the launcher's environment the same command packs.
  const auto plain = run_command(pack);
  EXPECT_EQ(plain.status, 0) << plain.output;
  EXPECT_TRUE(fs::exists(dir / "p.csv"));
}

TEST(coupling_Faults, WallTimeLimitIsNotStoredInTheFolder) {
  // --max-wall-time limits one session. It used to be written into DIR/case.yaml, so a run resumed from
  // that file stopped again at the same limit. Stopped at its first checkpoint (genesis takes longer than
  // the limit), the run resumes from its own case.yaml to the end.
  ScratchDir dir;
  const fs::path out = dir / "run";
  const auto first =
      run_command(exe() + " run " + quoted(creep_case()) + " --out " + quoted(out) + " --max-wall-time 0.3");
  ASSERT_EQ(first.status, 1) << first.output;
  ASSERT_TRUE(fs::exists(out / kCheckpointFile)) << first.output;
  EXPECT_NE(testing::read_text(out / "case.yaml").find("max_wall_time: 0 s"), std::string::npos);
  const auto resumed =
      run_command(exe() + " run " + quoted(out / "case.yaml") + " --out " + quoted(out) + " --resume");
  EXPECT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_EQ(resumed.output.find("wall-time limit"), std::string::npos) << resumed.output;
  EXPECT_FALSE(fs::exists(out / kCheckpointFile));
}

TEST(coupling_Faults, KilledRunLeavesPartFilesThatOpenAndSaysHowToGoOn) {
  // kill -9 during genesis: every .h5.part file opens in h5py with its (empty) tables; they used to be
  // 96-byte files no reader could open until their first flush (cracks.h5.part until the first crack).
  // --resume then says there is no checkpoint and how to run the case again.
  if (!has_h5py()) GTEST_SKIP() << "no h5py for " << testing::system_python();
  ScratchDir dir;
  const fs::path out = dir / "run";
  testing::write_text(dir / "kill.sh", exe() + " run " + quoted(creep_case()) + " --out " + quoted(out) +
                                           " > /dev/null 2>&1 & pid=$!\n"
                                           "while ! grep -q 'genesis: placed' " +
                                           quoted(out / "run.log.part") +
                                           " 2>/dev/null; do sleep 0.01; done\n"
                                           "kill -KILL $pid; wait $pid; echo \"exit status $?\"\n");
  const auto killed = run_command("sh " + quoted(dir / "kill.sh"));
  ASSERT_NE(killed.output.find("exit status 137"), std::string::npos) << killed.output;
  ASSERT_FALSE(fs::exists(out / kCheckpointFile));
  const auto tables = h5py_tables(out, dir);
  EXPECT_EQ(tables.status, 0) << tables.output;
  for (const char *line : {"histories.h5.part dem 0", "cracks.h5.part cracks 0", "snapshots.h5.part opens"})
    EXPECT_NE(tables.output.find(line), std::string::npos) << line << "\n" << tables.output;
  const auto resume =
      run_command(exe() + " run " + quoted(creep_case()) + " --out " + quoted(out) + " --resume");
  EXPECT_EQ(resume.status, 2) << resume.output;
  EXPECT_NE(resume.output.find("stopped before its first checkpoint"), std::string::npos) << resume.output;
  EXPECT_NE(resume.output.find("without --resume, with --force: `rockcreep run " + creep_case().string() +
                               " --out " + out.string() + " --force`"),
            std::string::npos)
      << resume.output;
}

TEST(coupling_Faults, SigtermDuringGenesisStopsPromptly) {
  // The default 50 x 100 mm specimen's genesis takes seconds; a stop used to wait for its end (and the
  // relaxation after bonding). Genesis now polls the stop: the run ends at once, stopped, without a
  // checkpoint, and says how to run the case again.
  ScratchDir dir;
  const fs::path out = dir / "run";
  const fs::path ucs = testing::source_dir() / "validation/cases/ucs.yaml";
  testing::write_text(dir / "term.sh",
                      exe() + " run " + quoted(ucs) + " --out " + quoted(out) + " --threads 1 > " +
                          quoted(dir / "err.txt") +
                          " 2>&1 & pid=$!\n"
                          "while ! grep -q 'genesis: placed' " +
                          quoted(out / "run.log.part") +
                          " 2>/dev/null; do sleep 0.01; done\n"
                          "t0=$(date +%s.%N); kill -TERM $pid; wait $pid; status=$?; t1=$(date +%s.%N)\n"
                          "echo \"exit status $status\"; echo \"stopped in $t0 $t1\"\n");
  const auto r = run_command("sh " + quoted(dir / "term.sh"));
  const std::string err = testing::read_text(dir / "err.txt");
  EXPECT_NE(r.output.find("exit status 1"), std::string::npos) << r.output << err;
  double t0 = 0, t1 = 1e9;
  const std::size_t at = r.output.find("stopped in ");
  ASSERT_NE(at, std::string::npos) << r.output;
  std::istringstream(r.output.substr(at + 11)) >> t0 >> t1;
  EXPECT_LT(t1 - t0, 0.5) << "s from SIGTERM to the exit\n" << err;
  EXPECT_NE(err.find("stopped during genesis"), std::string::npos) << err;
  EXPECT_NE(err.find("--force"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out / kCheckpointFile));
  EXPECT_NE(testing::read_text(out / "summary.json").find("\"status\": \"stopped\""), std::string::npos);
}

TEST(coupling_Faults, BufferedCracksReachTheDiskWithoutANewCrack) {
  // Cracks were flushed only when the next crack came, so one buffered crack could stay off the disk for
  // the rest of a hold. Every history sample now flushes the crack table when a flush is due.
  if (!has_h5py()) GTEST_SKIP() << "no h5py for " << testing::system_python();
  ScratchDir dir;
  const fs::path out = dir / "run";
  std::string seen;
  Engines engines;
  engines.dem_validate = [](const dem::Config &) {};
  engines.dem_run = [&](const dem::Config &, dem::Observer &o) {
    dem::Crack crack;
    crack.ball_i = 1, crack.ball_j = 2;
    o.on_crack(crack);  // right after the file's creation: no flush is due yet
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    o.on_sample(dem::HistorySample{});
    seen = h5py_tables(out, dir).output;
    return dem::Result{};
  };
  RunOptions opts;
  opts.out = out;
  opts.flush_interval_s = 0.1;
  Case c = load_case(creep_case());
  c.dem.output.snapshot_count = 0;
  const RunOutcome r = run_case(c, engines, opts);
  EXPECT_EQ(r.exit_status, 0);
  EXPECT_NE(seen.find("cracks.h5.part cracks 1"), std::string::npos) << seen;
  EXPECT_NE(seen.find("histories.h5.part dem 1"), std::string::npos) << seen;
}

}  // namespace
}  // namespace rockcreep::coupling
