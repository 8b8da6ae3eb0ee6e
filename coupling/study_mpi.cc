#include "coupling/study_mpi.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#ifdef ROCKCREEP_HAVE_MPI
#include <mpi.h>
#endif

namespace rockcreep::coupling {

bool started_by_mpirun() {
  for (const char *var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    const char *v = std::getenv(var);
    if (v && std::atoi(v) > 1) return true;
  }
  return false;
}

int mpirun_rank() {
  for (const char *var : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"}) {
    if (const char *v = std::getenv(var)) return std::atoi(v);
  }
  return 0;
}

struct StudyWorld::Shared {
  std::mutex mpi;  // rank 0: one thread at a time in MPI (MPI_THREAD_SERIALIZED)
  std::mutex ranks;
  std::vector<int> free_ranks;
};

#ifdef ROCKCREEP_HAVE_MPI

namespace {

// Message tags: rank 0 -> rank k: a case to run, stop it, the study is over; rank k -> rank 0: the case's
// last message, its result.
constexpr int kRequest = 11, kProgress = 12, kResult = 13, kStop = 14, kQuit = 15;

std::vector<std::string> split_lines(const std::string &text, std::size_t fields) {
  std::vector<std::string> out;
  std::size_t b = 0;
  for (std::size_t i = 0; i + 1 < fields; ++i) {
    const std::size_t e = text.find('\n', b);
    out.push_back(text.substr(b, e == std::string::npos ? std::string::npos : e - b));
    b = e == std::string::npos ? text.size() : e + 1;
  }
  out.push_back(text.substr(std::min(b, text.size())));  // the last field may hold newlines
  return out;
}

std::string encode(const LaunchRequest &r) {
  return std::to_string(static_cast<int>(r.mode)) + "\n" + r.name + "\n" + r.case_file.string() + "\n" +
         r.specimens.string() + "\n" + r.out.string();
}
LaunchRequest decode_request(const std::string &m) {
  const auto f = split_lines(m, 5);
  LaunchRequest r;
  r.mode = static_cast<LaunchRequest::Mode>(std::atoi(f[0].c_str()));
  r.name = f[1], r.case_file = f[2], r.specimens = f[3], r.out = f[4];
  return r;
}
std::string encode(const LaunchResult &r) {
  return std::to_string(r.exit_status) + "\n" + (r.started ? "1" : "0") + "\n" + r.where + "\n" +
         r.last_error;
}
LaunchResult decode_result(const std::string &m) {
  const auto f = split_lines(m, 4);
  LaunchResult r;
  r.exit_status = std::atoi(f[0].c_str());
  r.started = f[1] == "1";
  r.where = f[2], r.last_error = f[3];
  return r;
}

void send(const std::string &m, int to, int tag) {
  MPI_Send(m.data(), static_cast<int>(m.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}
// Receives the message `status` announced.
std::string receive(const MPI_Status &status) {
  int n = 0;
  MPI_Get_count(&status, MPI_CHAR, &n);
  std::string m(static_cast<std::size_t>(n), '\0');
  MPI_Recv(m.data(), n, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return m;
}

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

}  // namespace

StudyWorld::StudyWorld() : shared_(std::make_shared<Shared>()) {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
    if (provided < MPI_THREAD_SERIALIZED) {
      MPI_Finalize();
      throw std::runtime_error("this MPI cannot be called from the study's threads (MPI_THREAD_SERIALIZED)");
    }
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  for (int r = size_ - 1; r >= 1; --r) shared_->free_ranks.push_back(r);
}

StudyWorld::~StudyWorld() {
  if (rank_ == 0) {
    const std::lock_guard<std::mutex> lock(shared_->mpi);
    for (int r = 1; r < size_; ++r) send("", r, kQuit);
  }
  MPI_Finalize();
}

CaseLauncher StudyWorld::dealer() {
  auto sh = shared_;
  return [sh](const LaunchRequest &r) {
    LaunchResult res;
    int rank = 0;
    {
      const std::lock_guard<std::mutex> lock(sh->ranks);
      if (sh->free_ranks.empty()) {
        res.last_error = "error: no free MPI rank (the study runs at most ranks - 1 cases at a time)";
        return res;
      }
      rank = sh->free_ranks.back();
      sh->free_ranks.pop_back();
    }
    {
      const std::lock_guard<std::mutex> lock(sh->mpi);
      send(encode(r), rank, kRequest);
    }
    bool stop_sent = false, done = false;
    while (!done) {
      std::string progress;
      bool got = false;
      {
        const std::lock_guard<std::mutex> lock(sh->mpi);
        int flag = 0;
        MPI_Status status;
        MPI_Iprobe(rank, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
        if (flag) {
          got = true;
          const std::string m = receive(status);
          if (status.MPI_TAG == kResult) {
            res = decode_result(m);
            done = true;
          } else {
            progress = m;
          }
        }
        if (!done && !stop_sent && r.stop && r.stop->load()) {
          send("", rank, kStop);
          stop_sent = true;
        }
      }
      if (!progress.empty() && r.progress) r.progress(progress);
      if (!got) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    const std::lock_guard<std::mutex> lock(sh->ranks);
    sh->free_ranks.push_back(rank);
    return res;
  };
}

void StudyWorld::serve(const std::atomic<bool> *stop) {
  const CaseLauncher local = process_launcher(std::filesystem::read_symlink("/proc/self/exe"));
  // This node's cores are shared by the ranks on it.
  const char *local_size = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
  const int ranks_here = std::max(1, local_size ? std::atoi(local_size) : 1);
  const int threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / ranks_here);
  const std::string where = "rank " + std::to_string(rank_) + " on " + host_name();
  for (;;) {
    // Waits without a blocking probe, which would keep a core busy while other ranks run their cases.
    MPI_Status status;
    for (int flag = 0; !flag;) {
      MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
      if (!flag) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    const std::string m = receive(status);
    if (status.MPI_TAG == kQuit) return;
    if (status.MPI_TAG != kRequest) continue;  // a stop that came after its case ended

    LaunchRequest r = decode_request(m);
    r.threads = threads;
    std::atomic<bool> case_stop{false}, finished{false};
    std::mutex message_mutex;
    std::string latest;
    r.stop = &case_stop;
    r.progress = [&](const std::string &line) {
      const std::lock_guard<std::mutex> lock(message_mutex);
      latest = line;
    };
    LaunchResult res;
    std::thread run([&] {
      try {
        res = local(r);
      } catch (const std::exception &e) {
        res.exit_status = 1, res.last_error = std::string("error: ") + e.what();
      }
      finished = true;
    });
    auto last_sent = std::chrono::steady_clock::now();
    while (!finished) {
      int flag = 0;
      MPI_Iprobe(0, kStop, MPI_COMM_WORLD, &flag, &status);
      if (flag) {
        receive(status);
        case_stop = true;
      }
      if (stop && stop->load()) case_stop = true;
      const auto now = std::chrono::steady_clock::now();
      if (now - last_sent > std::chrono::seconds(1)) {
        std::string line;
        {
          const std::lock_guard<std::mutex> lock(message_mutex);
          line.swap(latest);
        }
        if (!line.empty()) send(line, 0, kProgress);
        last_sent = now;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    run.join();
    res.where = where;
    send(encode(res), 0, kResult);
  }
}

#else

StudyWorld::StudyWorld() {
  throw std::runtime_error(
      "this rockcreep is built without MPI, so a study cannot be dealt to MPI ranks; run it without mpirun");
}
StudyWorld::~StudyWorld() = default;
CaseLauncher StudyWorld::dealer() { return {}; }
void StudyWorld::serve(const std::atomic<bool> *) {}

#endif

}  // namespace rockcreep::coupling
