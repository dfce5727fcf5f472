// The sweep over MPI ranks: one rank hands out cases, the others run them (mpi_sweep.hpp).
// What travels: a case index to a worker (8 bytes), its record back as JSON text (about
// 1 kB); nothing else, so a case costs one round trip whatever its size.
#include "cli/mpi_sweep.hpp"

#include <cstdint>
#include <cstdlib>
#include <deque>
#include <vector>

#ifdef STPLACE_MPI
#include <mpi.h>
#endif

namespace stplace::cli {

#ifdef STPLACE_MPI

namespace {
bool g_started = false;
constexpr int kTagWork = 1, kTagRecord = 2;
constexpr std::uint64_t kStop = ~std::uint64_t{0};

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "SLURM_STEP_NUM_TASKS"})
    if (std::getenv(v)) return true;
  return false;
}
}  // namespace

bool mpi_built() {
  return true;
}

void mpi_start(int& argc, char**& argv, int& rank, int& size) {
  rank = 0;
  size = 1;
  if (!launched_by_mpi()) return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  g_started = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
}

void mpi_stop() {
  if (g_started) MPI_Finalize();
  g_started = false;
}

SweepExecutor mpi_sweep_executor(const std::atomic<bool>* stop, int size) {
  return [stop, size](const std::vector<SweepCase>& pending,
                      const std::function<void(const nlohmann::json&)>& finished) {
    std::size_t next = 0, outstanding = 0;
    const auto hand_out = [&](int worker) {
      std::uint64_t what = kStop;
      if (next < pending.size() && !(stop && stop->load())) {
        what = pending[next++].index;
        ++outstanding;
      }
      MPI_Send(&what, 1, MPI_UINT64_T, worker, kTagWork, MPI_COMM_WORLD);
    };
    // The next record from any worker: its text and who sent it.
    const auto receive = [](int& from) {
      MPI_Status status;
      MPI_Probe(MPI_ANY_SOURCE, kTagRecord, MPI_COMM_WORLD, &status);
      int length = 0;
      MPI_Get_count(&status, MPI_CHAR, &length);
      std::string text(static_cast<std::size_t>(length), '\0');
      MPI_Recv(text.data(), length, MPI_CHAR, status.MPI_SOURCE, kTagRecord, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      from = status.MPI_SOURCE;
      return text;
    };
    for (int w = 1; w < size; ++w) hand_out(w);
    while (outstanding > 0) {
      int from = 0;
      const std::string text = receive(from);
      --outstanding;
      try {
        finished(nlohmann::json::parse(text));
      } catch (...) {
        // The journal cannot keep it (a full disk): stop every worker, the one that sent
        // it and each one still running a case once it reports, then say why.
        const std::uint64_t halt = kStop;
        MPI_Send(&halt, 1, MPI_UINT64_T, from, kTagWork, MPI_COMM_WORLD);
        for (; outstanding > 0; --outstanding) {
          receive(from);
          MPI_Send(&halt, 1, MPI_UINT64_T, from, kTagWork, MPI_COMM_WORLD);
        }
        throw;
      }
      hand_out(from);  // the next case, or stop
    }
  };
}

void mpi_sweep_release(int size) {
  const std::uint64_t halt = kStop;
  for (int w = 1; w < size; ++w) MPI_Send(&halt, 1, MPI_UINT64_T, w, kTagWork, MPI_COMM_WORLD);
}

void mpi_sweep_worker(const SweepSpec& spec, int threads) {
  const std::vector<SweepCase> cases = sweep_cases(spec);
  for (;;) {
    std::uint64_t index = kStop;
    MPI_Recv(&index, 1, MPI_UINT64_T, 0, kTagWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (index == kStop || index >= cases.size()) return;
    const std::string text = run_sweep_case(spec, cases[index], threads).dump();
    MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, 0, kTagRecord, MPI_COMM_WORLD);
  }
}

namespace {
// MPI_COMM_WORLD: the counts gathered on rank 0 (sizes first, then MPI_Gatherv), the
// announcements broadcast from it (length, then the doubles: exact).
class WorldTeam final : public ReplicationTeam {
 public:
  WorldTeam() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  std::vector<std::uint64_t> gather(const std::vector<std::uint64_t>& mine) override {
    const int count = static_cast<int>(mine.size());
    const auto n = static_cast<std::size_t>(size_);
    std::vector<int> counts(n), offsets(n);
    MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::vector<std::uint64_t> all;
    if (rank_ == 0) {
      int total = 0;
      for (std::size_t i = 0; i < n; ++i) {
        offsets[i] = total;
        total += counts[i];
      }
      all.resize(static_cast<std::size_t>(total));
    }
    MPI_Gatherv(mine.data(), count, MPI_UINT64_T, all.data(), counts.data(), offsets.data(),
                MPI_UINT64_T, 0, MPI_COMM_WORLD);
    return all;
  }

  std::vector<double> broadcast(const std::vector<double>& message) override {
    std::uint64_t length = rank_ == 0 ? message.size() : 0;
    MPI_Bcast(&length, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    std::vector<double> out = rank_ == 0 ? message : std::vector<double>(length);
    MPI_Bcast(out.data(), static_cast<int>(length), MPI_DOUBLE, 0, MPI_COMM_WORLD);
    return out;
  }

 private:
  int rank_ = 0, size_ = 1;
};
}  // namespace

std::unique_ptr<ReplicationTeam> mpi_team() {
  if (!g_started) return nullptr;
  return std::make_unique<WorldTeam>();
}

#else

std::unique_ptr<ReplicationTeam> mpi_team() {
  return nullptr;
}

bool mpi_built() {
  return false;
}
void mpi_start(int&, char**&, int& rank, int& size) {
  rank = 0;
  size = 1;
}
void mpi_stop() {}
SweepExecutor mpi_sweep_executor(const std::atomic<bool>*, int) {
  return {};
}
void mpi_sweep_release(int) {}
void mpi_sweep_worker(const SweepSpec&, int) {}

#endif

}  // namespace stplace::cli
