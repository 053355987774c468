// The timed loops of `raygrid bench`: the same loop shape for both peers, results written to
// a preallocated array, nothing else inside the clock.
#include "raygrid/cli/bench_trace.h"

#include <algorithm>
#include <chrono>
#include <ctime>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace raygrid {

namespace {

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// Runs body(begin, end) over [0, n) and times it as TraceTiming describes. Blocks of 256 rays
// keep neighbouring (coherent) rays on one thread, as a tiled renderer would.
template <class Body>
TraceTiming timed(std::size_t n, int threads, Body&& body) {
  TraceTiming timing;
  if (threads <= 1) {
    timing.cpuTime = true;
    const double t0 = threadCpuSeconds();
    body(std::size_t(0), n);
    timing.seconds = threadCpuSeconds() - t0;
    return timing;
  }
  tbb::task_arena arena(threads);
  const auto t0 = std::chrono::steady_clock::now();
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256),
                      [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
  });
  timing.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return timing;
}

}  // namespace

TraceTiming traceRaygrid(const World& world, const BenchRaySet& set, int threads, BenchResults& results) {
  results.assign(set.size(), kInfinity);
  const Ray* rays = set.rays.data();
  const double* tmax = set.tmax.data();
  double* out = results.data();
  if (set.kind == BenchRayKind::Shadow)
    return timed(set.size(), threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) out[i] = world.occluded(rays[i], tmax[i]) ? 1.0 : kInfinity;
    });
  return timed(set.size(), threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const auto h = world.intersect(rays[i], tmax[i]);
      out[i] = h ? h->t : kInfinity;
    }
  });
}

TraceTiming traceRaygridPackets(const World& world, const BenchRaySet& set, int threads, BenchResults& results) {
  results.assign(set.size(), kInfinity);
  const Ray* rays = set.rays.data();
  const double* tmax = set.tmax.data();
  double* out = results.data();
  constexpr std::size_t kN = Grid::kPacketSize;
  if (set.kind == BenchRayKind::Shadow)
    return timed(set.size(), threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; i += kN) {
        const std::size_t count = std::min(kN, e - i);
        const unsigned hit = world.occluded8(rays + i, tmax + i, (1u << count) - 1);
        for (std::size_t k = 0; k < count; ++k) out[i + k] = hit >> k & 1 ? 1.0 : kInfinity;
      }
    });
  return timed(set.size(), threads, [&](std::size_t b, std::size_t e) {
    Hit hits[kN];
    for (std::size_t i = b; i < e; i += kN) {
      const std::size_t count = std::min(kN, e - i);
      const unsigned found = world.intersect8(rays + i, tmax + i, (1u << count) - 1, hits);
      for (std::size_t k = 0; k < count; ++k) out[i + k] = found >> k & 1 ? hits[k].t : kInfinity;
    }
  });
}

TraversalStats countRaygrid(const World& world, const BenchRaySet& set, bool packets) {
  TraversalStats stats;
  constexpr std::size_t kN = Grid::kPacketSize;
  Hit hits[kN];
  for (std::size_t i = 0; packets && i < set.size(); i += kN) {
    const unsigned valid = (1u << std::min(kN, set.size() - i)) - 1;
    if (set.kind == BenchRayKind::Shadow)
      (void)world.occluded8(&set.rays[i], &set.tmax[i], valid, &stats);
    else
      (void)world.intersect8(&set.rays[i], &set.tmax[i], valid, hits, &stats);
  }
  for (std::size_t i = 0; !packets && i < set.size(); ++i) {
    if (set.kind == BenchRayKind::Shadow)
      (void)world.occluded(set.rays[i], set.tmax[i], &stats);
    else
      (void)world.intersect(set.rays[i], set.tmax[i], &stats);
  }
  return stats;
}

#ifdef RAYGRID_HAVE_EMBREE
TraceTiming traceEmbree(const EmbreeScene& scene, const BenchRaySet& set, int threads, BenchResults& results) {
  results.assign(set.size(), kInfinity);
  const Ray* rays = set.rays.data();
  const double* tmax = set.tmax.data();
  double* out = results.data();
  const RTCScene handle = scene.handle();
  if (set.kind == BenchRayKind::Shadow)
    return timed(set.size(), threads, [&](std::size_t b, std::size_t e) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      for (std::size_t i = b; i < e; ++i) {
        RTCRayHit rh = toEmbreeRay(rays[i], tmax[i], 0);
        rtcOccluded1(handle, &context, &rh.ray);
        out[i] = rh.ray.tfar < 0 ? 1.0 : kInfinity;
      }
    });
  return timed(set.size(), threads, [&](std::size_t b, std::size_t e) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (std::size_t i = b; i < e; ++i) {
      RTCRayHit rh = toEmbreeRay(rays[i], tmax[i], 0);
      rtcIntersect1(handle, &context, &rh);
      out[i] = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID ? double(rh.ray.tfar) : kInfinity;
    }
  });
}

TraceTiming traceEmbreePackets(const EmbreeScene& scene, const BenchRaySet& set, int threads, bool coherent,
                               BenchResults& results) {
  results.assign(set.size(), kInfinity);
  const Ray* rays = set.rays.data();
  const double* tmax = set.tmax.data();
  double* out = results.data();
  const RTCScene handle = scene.handle();
  constexpr std::size_t kN = 8;
  const bool shadow = set.kind == BenchRayKind::Shadow;
  return timed(set.size(), threads, [&](std::size_t b, std::size_t e) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    alignas(32) int valid[kN];
    RTCRayHit8 rh;
    for (std::size_t i = b; i < e; i += kN) {
      const std::size_t count = std::min(kN, e - i);
      for (std::size_t k = 0; k < kN; ++k) {
        valid[k] = k < count ? -1 : 0;
        if (k < count) setEmbreeLane(rh, int(k), rays[i + k], tmax[i + k], 0);
      }
      if (shadow) {
        rtcOccluded8(valid, handle, &context, &rh.ray);
        for (std::size_t k = 0; k < count; ++k) out[i + k] = rh.ray.tfar[k] < 0 ? 1.0 : kInfinity;
      } else {
        rtcIntersect8(valid, handle, &context, &rh);
        for (std::size_t k = 0; k < count; ++k)
          out[i + k] = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID ? double(rh.ray.tfar[k]) : kInfinity;
      }
    }
  });
}
#endif

}  // namespace raygrid
