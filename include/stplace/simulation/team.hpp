#pragma once
// Processes sharing one problem's replications (evaluate and optimize
// --mpi-replications): process `rank` of `size` flies and counts a block of the
// replications, the counts meet on process 0 in replication order, and process 0
// finishes every evaluation, bit for bit what one process computes (the sums of
// docs/model.md 9 run over replications in the same order). The library has no
// MPI: the command line implements the two exchanges with it (src/cli/mpi_sweep.cpp).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace stplace {

class ReplicationTeam {
 public:
  virtual ~ReplicationTeam() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;

  /// Every process calls it with its packed counts (count_replications' form); process 0
  /// gets every process's, concatenated in rank order, the others an empty vector.
  virtual std::vector<std::uint64_t> gather(const std::vector<std::uint64_t>& mine) = 0;
  /// Process 0 passes a message (what the others are to do next) and gets it back; every
  /// other process passes anything and gets process 0's message.
  virtual std::vector<double> broadcast(const std::vector<double>& message) = 0;

  bool root() const { return rank() == 0; }
  /// This process's replications of R: [first(R), last(R)), blocks in rank order
  /// differing in size by at most one (a process may have none when size > R).
  std::size_t first(std::size_t replications) const { return block_edge(replications, rank()); }
  std::size_t last(std::size_t replications) const { return block_edge(replications, rank() + 1); }

 private:
  std::size_t block_edge(std::size_t replications, int r) const {
    return static_cast<std::size_t>(r) * replications / static_cast<std::size_t>(size());
  }
};

}  // namespace stplace
