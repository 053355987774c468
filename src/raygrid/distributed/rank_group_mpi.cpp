#include <mpi.h>

#include <cstdlib>
#include <stdexcept>

#include <fmt/format.h>

#include "raygrid/distributed/rank_group.h"

namespace raygrid {

RankGroup::RankGroup(int launchedRanks) {
  // Open MPI's shared-memory transport reads a large message straight out of the sender's
  // memory (CMA); when the sender has been killed that read fails and ends the receiver at once,
  // silently, so rank 0 could not say that no image is written. Copied through the shared
  // segment, a killed sender's message just never arrives and rank 0 is ended by mpirun's
  // SIGTERM, which it reports. Tile results are small, so the copy costs nothing measurable.
  // A value the user set is kept.
  setenv("OMPI_MCA_btl_vader_single_copy_mechanism", "none", /*overwrite=*/0);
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
