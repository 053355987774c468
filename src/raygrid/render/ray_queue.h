// The ray queue: every ray carries its pixel, the fraction of the pixel's colour it
// computes (its weight), its depth and random stream; rendering is popping rays until empty.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "raygrid/math/random.h"
#include "raygrid/math/ray.h"
#include "raygrid/render/render_stats.h"

namespace raygrid {

struct QueuedRay {
  Ray ray;
  double tmax = kInfinity;
  Color weight;  // filter weight × every reflectance, transmission, texture above it;
                 // for a shadow ray, the whole contribution it adds if unoccluded
  RandomStream rng;
  std::uint64_t pixelKey = 0;  // the same for every sample of a pixel: keys its stratum orders
  std::uint32_t pixel = 0;     // index into the tile being rendered
  std::uint32_t sample = 0;    // sample index within the pixel (stratum selection)
  std::uint8_t depth = 0;      // 0 for eye rays
  RayKind kind = RayKind::Eye;
  std::uint16_t light = 0;  // shadow rays: the light they go to
  // Shadow rays: a ShadowOcclusion found in a packet, -1 not yet. A packet that also walked the
  // ray across round glass (Shader::answerShadows) leaves Clear with the weight that reaches the
  // light, or Opaque.
  std::int8_t shadowAnswer = -1;
  // Other rays answered in a packet: their hit's index in the table of the packets' hits
  // (Renderer), kPacketMiss when they hit nothing; kTraceAlone: traced by itself when popped.
  std::int32_t packetHit = kTraceAlone;
  static constexpr std::int32_t kPacketMiss = -1, kTraceAlone = -2;
};

// FIFO of one worker: rays are processed in the order they are generated. Each worker owns one,
// so pushing and popping take no lock; the eye rays that feed it are generated lazily per tile.
// Traced as packets, the queue also keeps a mark: the rays before it have been offered to a
// packet (answered, or left to be traced alone), those from it on were pushed since.
class RayQueue {
 public:
  void push(const QueuedRay& r) { m_rays.push_back(r); }
  // Pushes a copy of r and returns it, for the caller to change in place (r must not be one of
  // this queue's rays: pushing can move them).
  QueuedRay& pushCopy(const QueuedRay& r) { return m_rays.emplace_back(r); }
  bool empty() const { return m_head == m_rays.size(); }
  QueuedRay pop() {
    QueuedRay r = front();
    dropFront();
    return r;
  }
  // The next ray, in place: valid until the next push (which can move the rays) or drop.
  const QueuedRay& front() const { return m_rays[m_head]; }
  void dropFront() {
    if (++m_head == m_rays.size()) clear();  // reuse storage: the queue never grows past one tree
  }
  // Drops every queued ray (a flush).
  void clear() {
    m_rays.clear();
    m_head = 0;
    m_offered = 0;
  }
  std::size_t size() const { return m_rays.size() - m_head; }
  // The queued rays, first to be popped first, to be answered in place (shadow packets).
  QueuedRay* begin() { return m_rays.data() + m_head; }
  QueuedRay* end() { return m_rays.data() + m_rays.size(); }
  // Packets: the rays not yet offered to one, and whether the next to be popped has been.
  QueuedRay* unoffered() { return m_rays.data() + std::max(m_head, m_offered); }
  void markOffered() { m_offered = m_rays.size(); }
  bool headOffered() const { return m_head < m_offered; }

 private:
  std::vector<QueuedRay> m_rays;
  std::size_t m_head = 0;
  std::size_t m_offered = 0;  // rays [0, m_offered) of m_rays have been offered to a packet
};

}  // namespace raygrid
