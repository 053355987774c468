// How many ranks the launcher started, read from the variables mpirun, srun and Hydra set, so a
// program can tell it runs under MPI before (or without) initializing it.
#pragma once

namespace raygrid {

// The number of ranks of this launch: Open MPI's OMPI_COMM_WORLD_SIZE, PMI_SIZE (MPICH's Hydra,
// Slurm's PMI2), Slurm's SLURM_STEP_NUM_TASKS inside a job step, at least 2 when a PMIx rank
// above 0 is set; 1 when none is set.
int launchedRankCount();
// This process's rank among them (OMPI_COMM_WORLD_RANK, PMIX_RANK, PMI_RANK, SLURM_PROCID), 0
// when none is set: lets a build without MPI speak once, from rank 0.
int launchedRank();

}  // namespace raygrid
