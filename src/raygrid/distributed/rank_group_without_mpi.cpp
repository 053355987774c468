// A build without MPI: the render refuses a launch of several ranks instead of rendering the
// whole image once per rank.
#include <stdexcept>

#include <fmt/format.h>

#include "raygrid/distributed/frame_across_ranks.h"
#include "raygrid/distributed/rank_group.h"

namespace raygrid {

RankGroup::RankGroup(int launchedRanks) {
  throw std::runtime_error(fmt::format(
      "raygrid: error: launched as {} MPI ranks, but this raygrid is built without MPI (install libopenmpi-dev "
      "and rebuild with -DRAYGRID_MPI=ON), so it cannot share one image between them",
      launchedRanks));
}

RankGroup::~RankGroup() = default;

int RankGroup::firstFailure(bool failed) { return failed ? 0 : -1; }

bool RankGroup::builtIn() { return false; }

DistributedFrame renderFrameAcrossRanks(RankGroup&, Renderer&, const World&, const Camera&, const FrameProgressHook&) {
  throw std::logic_error("renderFrameAcrossRanks: built without MPI");
}

}  // namespace raygrid
