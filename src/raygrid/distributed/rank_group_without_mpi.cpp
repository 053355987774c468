// A build without MPI: the render refuses a launch of several ranks instead of rendering the
// whole image once per rank. Also the lean raygrid's rank group, which never meets such a launch
// (it hands them to raygrid-full) and answers builtIn() for the build.
#include <stdexcept>

#include "raygrid/distributed/frame_across_ranks.h"
#include "raygrid/distributed/rank_group.h"

namespace raygrid {

// Callers check builtIn() first and say so to the user.
RankGroup::RankGroup(int) { throw std::logic_error("RankGroup: built without MPI"); }

RankGroup::~RankGroup() = default;

int RankGroup::firstFailure(bool failed) { return failed ? 0 : -1; }

bool RankGroup::builtIn() { return RAYGRID_BUILD_HAS_MPI; }

DistributedFrame renderFrameAcrossRanks(RankGroup&, Renderer&, const World&, const Camera&, const FrameProgressHook&) {
  throw std::logic_error("renderFrameAcrossRanks: built without MPI");
}

}  // namespace raygrid
