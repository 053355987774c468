// One frame rendered by every rank of a RankGroup: rank 0 hands out work units (one tile, one
// pass) as ranks ask, renders with its own threads too, and adds what comes back in the order
// one process would, so the image is byte-identical to a single-process render.
#pragma once

#include <functional>
#include <vector>

#include "raygrid/distributed/rank_group.h"
#include "raygrid/distributed/rank_report.h"
#include "raygrid/render/renderer.h"

namespace raygrid {

struct DistributedFrame {
  Image image;                    // rank 0: each pixel normalized by its finished samples
  RenderProgress progress;        // rank 0
  std::vector<RankReport> ranks;  // rank 0: one per rank, in rank order
  double seconds = 0;             // rank 0: from the first unit handed out to the last report
};

// Rank 0 only: called every 50 ms or so with the frame's progress; false cancels the frame
// (Ctrl-C), which keeps the units already added.
using FrameProgressHook = std::function<bool(const RenderProgress&)>;

// Collective: every rank calls it with the same world, camera and settings (the renderer's).
// Work in flight per rank: three last-pass units' worth per thread (one rendering, two asked for
// ahead), so a rank does not wait for rank 0's answers.
DistributedFrame renderFrameAcrossRanks(RankGroup& group, Renderer& renderer, const World& world, const Camera& camera,
                                        const FrameProgressHook& onProgress);

}  // namespace raygrid
