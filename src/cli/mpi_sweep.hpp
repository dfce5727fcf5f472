#pragma once
// MPI for the command line (Open MPI; the only file that includes mpi.h is
// mpi_sweep.cpp, built when CMake finds MPI). Without MPI every function says so: one
// process, rank 0 of 1.
#include <atomic>
#include <memory>
#include <string>

#include "stplace/app/sweep.hpp"
#include "stplace/simulation/team.hpp"

namespace stplace::cli {

/// Starts MPI when the process was launched by mpirun/srun (their environment says so);
/// returns this process's rank and the number of ranks (0 and 1 otherwise).
void mpi_start(int& argc, char**& argv, int& rank, int& size);
/// Ends MPI if mpi_start started it.
void mpi_stop();
/// Whether the build has MPI at all.
bool mpi_built();

/// The sweep over `size` ranks, rank 0's side: it hands out cases one at a time (dynamic
/// load balancing, the next case to whichever rank reports first), hands each record to
/// run_sweep's journal, and stops handing out once `stop` is set.
SweepExecutor mpi_sweep_executor(const std::atomic<bool>* stop, int size);
/// Rank 0's side when the sweep ends before any case was handed out (a locked folder, a
/// journal of another study): tells every worker to stop, so none waits for ever.
void mpi_sweep_release(int size);
/// The other ranks' side: run the cases rank 0 hands out (each on `threads` threads) until
/// told to stop.
void mpi_sweep_worker(const SweepSpec& spec, int threads);

/// The ranks of MPI_COMM_WORLD as a ReplicationTeam (evaluate and optimize
/// --mpi-replications: replication blocks counted on every rank, finished on rank 0); null
/// without MPI or when the process was not launched by mpirun/srun.
std::unique_ptr<ReplicationTeam> mpi_team();

}  // namespace stplace::cli
