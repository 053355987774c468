// The timed loops of `raygrid bench`: the same loop shape for both peers, results written to
// a preallocated array, nothing else inside the clock.
#include "raygrid/cli/bench_trace.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <stdexcept>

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
// (or of 256 rays' packets) keep neighbouring (coherent) rays on one thread, as a tiled
// renderer would.
template <class Body>
TraceTiming timed(std::size_t n, int threads, Body&& body, std::size_t grain = 256) {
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
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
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

namespace {

// Packet p's lanes [first, first + width) through the kernel of that width (8 or 16 rays), into
// out in the set's order.
void raygridLanes(const World& world, bool shadow, const BenchPackets& packets, std::size_t p, std::size_t first,
                  std::size_t width, double* out, TraversalStats* stats) {
  const unsigned valid = packets.mask(p, first, width);
  if (!valid) return;
  const std::size_t base = p * packets.lanes() + first;
  const Ray* rays = packets.rays.data() + base;
  const double* tmax = packets.tmax.data() + base;
  const std::uint32_t* index = packets.index.data() + base;
  const bool wide = width == 16;
  if (shadow) {
    const unsigned hit = wide ? world.occluded16(rays, tmax, valid, stats) : world.occluded8(rays, tmax, valid, stats);
    for (std::size_t k = 0; k < width; ++k)
      if (valid >> k & 1) out[index[k]] = hit >> k & 1 ? 1.0 : kInfinity;
    return;
  }
  Hit hits[16];
  const unsigned found =
      wide ? world.intersect16(rays, tmax, valid, hits, stats) : world.intersect8(rays, tmax, valid, hits, stats);
  for (std::size_t k = 0; k < width; ++k)
    if (valid >> k & 1) out[index[k]] = found >> k & 1 ? hits[k].t : kInfinity;
}

// A packet of the bench: 8 lanes through the 8-ray calls, 16 (4x4 blocks) through the 16-ray
// calls.
void raygridPacket(const World& world, bool shadow, const BenchPackets& packets, std::size_t p, double* out,
                   TraversalStats* stats) {
  const std::size_t width = packets.lanes() == 16 ? 16 : Grid::kPacketSize;
  for (std::size_t first = 0; first < packets.lanes(); first += width)
    raygridLanes(world, shadow, packets, p, first, width, out, stats);
}

}  // namespace

TraceTiming traceRaygridPackets(const World& world, const BenchRaySet& set, const BenchPackets& packets, int threads,
                                BenchResults& results) {
  results.assign(set.size(), kInfinity);
  double* out = results.data();
  const bool shadow = set.kind == BenchRayKind::Shadow;
  const std::size_t lanes = packets.lanes();
  return timed(
      packets.packets(), threads,
      [&](std::size_t b, std::size_t e) {
        for (std::size_t p = b; p < e; ++p) raygridPacket(world, shadow, packets, p, out, nullptr);
      },
      256 / lanes);
}

TraversalStats countRaygrid(const World& world, const BenchRaySet& set, const BenchPackets* packets) {
  TraversalStats stats;
  if (packets) {
    BenchResults ignored(set.size());
    for (std::size_t p = 0; p < packets->packets(); ++p)
      raygridPacket(world, set.kind == BenchRayKind::Shadow, *packets, p, ignored.data(), &stats);
    return stats;
  }
  for (std::size_t i = 0; i < set.size(); ++i) {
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

namespace {

template <class RayHitN, std::size_t kN>
TraceTiming embreePackets(const EmbreeScene& scene, const BenchRaySet& set, const BenchPackets& packets, int threads,
                          bool coherent, BenchResults& results) {
  results.assign(set.size(), kInfinity);
  double* out = results.data();
  const RTCScene handle = scene.handle();
  const bool shadow = set.kind == BenchRayKind::Shadow;
  return timed(
      packets.packets(), threads,
      [&](std::size_t b, std::size_t e) {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        context.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
        alignas(64) int valid[kN];
        RayHitN rh;
        for (std::size_t p = b; p < e; ++p) {
          const std::uint32_t* index = packets.index.data() + p * kN;
          const Ray* rays = packets.rays.data() + p * kN;
          const double* tmax = packets.tmax.data() + p * kN;
          for (std::size_t k = 0; k < kN; ++k) {
            valid[k] = index[k] != BenchPackets::kNoRay ? -1 : 0;
            if (valid[k]) setEmbreeLane(rh, int(k), rays[k], tmax[k], 0);
          }
          if (shadow) {
            if constexpr (kN == 8)
              rtcOccluded8(valid, handle, &context, &rh.ray);
            else
              rtcOccluded16(valid, handle, &context, &rh.ray);
            for (std::size_t k = 0; k < kN; ++k)
              if (valid[k]) out[index[k]] = rh.ray.tfar[k] < 0 ? 1.0 : kInfinity;
          } else {
            if constexpr (kN == 8)
              rtcIntersect8(valid, handle, &context, &rh);
            else
              rtcIntersect16(valid, handle, &context, &rh);
            for (std::size_t k = 0; k < kN; ++k)
              if (valid[k])
                out[index[k]] = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID ? double(rh.ray.tfar[k]) : kInfinity;
          }
        }
      },
      256 / kN);
}

}  // namespace

TraceTiming traceEmbreePackets(const EmbreeScene& scene, const BenchRaySet& set, const BenchPackets& packets,
                               int threads, bool coherent, BenchResults& results) {
  if (packets.lanes() == 16) return embreePackets<RTCRayHit16, 16>(scene, set, packets, threads, coherent, results);
  if (packets.lanes() != 8) throw std::invalid_argument("bench: Embree packets are 8 or 16 rays");
  return embreePackets<RTCRayHit8, 8>(scene, set, packets, threads, coherent, results);
}
#endif

}  // namespace raygrid
