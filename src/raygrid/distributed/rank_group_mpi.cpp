#include <mpi.h>

#include <stdexcept>

#include <fmt/format.h>

#include "raygrid/distributed/rank_group.h"

namespace raygrid {

RankGroup::RankGroup(int launchedRanks) {
  int provided = 0;
  // Only the thread that constructs the group calls MPI; render threads never do.
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &m_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &m_size);
  char name[MPI_MAX_PROCESSOR_NAME] = {};
  int length = 0;
  MPI_Get_processor_name(name, &length);
  m_host.assign(name, std::size_t(length));
  if (m_size != launchedRanks) {
    const int size = m_size;
    MPI_Finalize();
    // srun without an MPI plugin starts N processes that each see one rank.
    throw std::runtime_error(
        fmt::format("raygrid: error: launched as {} ranks, but MPI sees {} (under Slurm, try srun --mpi=pmix)",
                    launchedRanks, size));
  }
}

RankGroup::~RankGroup() { MPI_Finalize(); }

int RankGroup::firstFailure(bool failed) {
  int mine = failed ? m_rank : m_size, lowest = m_size;
  MPI_Allreduce(&mine, &lowest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return lowest == m_size ? -1 : lowest;
}

bool RankGroup::builtIn() { return true; }

}  // namespace raygrid
