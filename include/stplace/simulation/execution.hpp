#pragma once
// How a computation runs, never what it computes: threads, a stop request, the memory
// the cached histories may take and the processes that share the replications. Every
// result is the same bits whatever is chosen here (docs/reliability.md), which is why these
// settings travel together, apart from the problem.
#include <atomic>
#include <cstddef>

namespace stplace {

class ReplicationTeam;  // team.hpp

/// The default memory budget of a HistoryCache: 4 GiB (a year at 10 s with 16
/// replications, 50 million steps, needs 1.6 GB).
inline constexpr std::size_t kDefaultHistoryCacheBytes = std::size_t{4} << 30;

struct ExecutionContext {
  /// A thread count alone is a context, every other setting at its default (the common
  /// case: evaluate_placement(setup, trackers, objective, 2)).
  ExecutionContext(int threads_ = 0) : threads(threads_) {}  // NOLINT(google-explicit-constructor)

  int threads = 0;  ///< 0 (or below): every core
  /// Set by another thread (Ctrl-C): a search stops after the evaluation under way and
  /// returns what it found; null: never.
  const std::atomic<bool>* stop = nullptr;
  /// What the cached attitude histories may take, bytes; replications past it are flown
  /// again at every evaluation (HistoryCache).
  std::size_t cache_bytes = kDefaultHistoryCacheBytes;
  /// The processes sharing the replications (--mpi-replications; team.hpp); null: this
  /// process alone. Every process of a team makes the same calls.
  ReplicationTeam* team = nullptr;

  /// This context with one setting changed, for building one in an expression:
  /// ExecutionContext(threads).with_team(&team).
  ExecutionContext with_stop(const std::atomic<bool>* flag) const {
    ExecutionContext c = *this;
    c.stop = flag;
    return c;
  }
  ExecutionContext with_cache_bytes(std::size_t bytes) const {
    ExecutionContext c = *this;
    c.cache_bytes = bytes;
    return c;
  }
  ExecutionContext with_team(ReplicationTeam* processes) const {
    ExecutionContext c = *this;
    c.team = processes;
    return c;
  }
};

}  // namespace stplace
