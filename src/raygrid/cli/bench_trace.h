// Timed tracing of one bench ray set through raygrid's World or through Embree, on one thread
// or on a TBB arena of n threads, writing every ray's result so that the peers can be compared.
#pragma once

#include "raygrid/accel/world.h"
#include "raygrid/cli/bench_rays.h"
#include "raygrid/peer/embree_scene.h"

namespace raygrid {

// One thread: thread CPU time of the calling thread, so that being descheduled on a shared
// machine does not count. More threads: wall time of the whole parallel loop.
struct TraceTiming {
  double seconds = 0;
  bool cpuTime = false;
};

// threads: 1 traces on the calling thread; n > 1 uses a TBB arena of n threads.
TraceTiming traceRaygrid(const World& world, const BenchRaySet& set, int threads, BenchResults& results);

// The set's rays in the packets of `packets`: 8-lane packets (4×2 blocks) through
// World::intersect8 / occluded8, 16-lane ones (4×4 blocks) through intersect16 / occluded16 (the
// frustum kernel on AVX-512, else two 8-ray packets). results are in the set's order.
TraceTiming traceRaygridPackets(const World& world, const BenchRaySet& set, const BenchPackets& packets, int threads,
                                BenchResults& results);

// Untimed: what the grid did for this set (cells visited and primitives tested), one thread, ray
// by ray, or in `packets` as traceRaygridPackets sends them.
TraversalStats countRaygrid(const World& world, const BenchRaySet& set, const BenchPackets* packets = nullptr);

#ifdef RAYGRID_HAVE_EMBREE
// rtcIntersect1 / rtcOccluded1 per ray, the ray converted to float in the loop (a few
// nanoseconds against the traversal, and what an application would do).
TraceTiming traceEmbree(const EmbreeScene& scene, const BenchRaySet& set, int threads, BenchResults& results);
// rtcIntersect8 / rtcOccluded8 (8 lanes) or rtcIntersect16 / rtcOccluded16 (16 lanes) on the
// packets traceRaygridPackets traces, with the context flag RTC_INTERSECT_CONTEXT_FLAG_COHERENT
// or _INCOHERENT (Embree's default).
TraceTiming traceEmbreePackets(const EmbreeScene& scene, const BenchRaySet& set, const BenchPackets& packets,
                               int threads, bool coherent, BenchResults& results);
#endif

}  // namespace raygrid
