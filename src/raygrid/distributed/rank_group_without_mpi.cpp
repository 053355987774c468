// A build without MPI: the render refuses a launch of several ranks instead of rendering the
// whole image once per rank.
#include <stdexcept>

#include "raygrid/distributed/frame_across_ranks.h"
#include "raygrid/distributed/rank_group.h"

namespace raygrid {

// Callers check builtIn() first and say so to the user.
RankGroup::RankGroup(int) { throw std::logic_error("RankGroup: built without MPI"); }

RankGroup::~RankGroup() = default;

int RankGroup::firstFailure(bool failed) { return failed ? 0 : -1; }

bool RankGroup::builtIn() { return false; }

DistributedFrame renderFrameAcrossRanks(RankGroup&, Renderer&, const World&, const Camera&, const FrameProgressHook&) {
  throw std::logic_error("renderFrameAcrossRanks: built without MPI");
}

}  // namespace raygrid
