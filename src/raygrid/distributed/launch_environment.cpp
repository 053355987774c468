#include "raygrid/distributed/launch_environment.h"

#include <algorithm>
#include <cstdlib>

namespace raygrid {

namespace {

// A count from an environment variable, 0 when it is unset or not a number.
int countFrom(const char* name) {
  const char* text = std::getenv(name);
  if (!text || !*text) return 0;
  char* end = nullptr;
  const long n = std::strtol(text, &end, 10);
  return *end == '\0' && n > 0 && n < (1 << 24) ? int(n) : 0;
}

}  // namespace

int launchedRankCount() {
  int ranks = 1;
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_STEP_NUM_TASKS"})
    ranks = std::max(ranks, countFrom(name));
  // PMIx gives no size in the environment; a rank above 0 alone says there are several.
  if (countFrom("PMIX_RANK") > 0) ranks = std::max(ranks, 2);
  return ranks;
}

int launchedRank() {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK", "SLURM_PROCID"})
    if (const int rank = countFrom(name); rank > 0) return rank;
  return 0;
}

}  // namespace raygrid
