// The ray sets `raygrid bench` and the Embree oracle test trace: primary rays through pixel
// centres, shadow rays to the first light and cosine-distributed secondary rays from every hit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "raygrid/accel/world.h"
#include "raygrid/math/ray.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

enum class BenchRayKind : std::uint8_t { Primary, Shadow, Secondary };

const char* benchRayKindName(BenchRayKind kind);

// One kind of ray, all with t in (0, tmax). Shadow sets are answered with occluded(), the
// others with intersect().
struct BenchRaySet {
  BenchRayKind kind = BenchRayKind::Primary;
  std::vector<Ray> rays;
  std::vector<double> tmax;
  std::vector<std::uint32_t> pixel;  // y * width + x of the primary ray each ray comes from
  std::size_t size() const { return rays.size(); }
};

struct BenchRays {
  BenchRaySet primary, shadow, secondary;
  std::string lightNote;  // which light the shadow rays go to, or why there are none
};

// Builds the three sets from a width×height image of `camera` over `world`. Primary rays are
// the renderer's own: Camera::pixelCentreRay in double, as `raygrid render` traces them;
// raygrid takes them as they are and Embree rounds each to float once, where the ray enters it
// (toEmbreeRay). Rounding them for raygrid too would trace a ray the renderer never traces (on
// teapot 6 the float-rounded eye changes raygrid's walk, not Embree's). Shadow and secondary
// rays start at World::surface of raygrid's primary hit, pushed off by offsetRayOrigin;
// secondary directions are cosine-distributed about the normal facing the eye, from the random
// stream (seed, pixel). Parallel (TBB) but deterministic.
//
// Every shadow and secondary origin and direction is exactly representable in float, so that
// Embree (float) and raygrid (double) trace the very same rays; otherwise the float rounding of
// an origin alone moves a hit at t = 1e-4 by more than the 1e-4 relative tolerance of the
// comparison. For that the push off the surface is 2^14 times offsetRayOrigin's usual one (2^-18
// of the coordinates' magnitude, 64 float ulps): rounding to float cannot put an origin back on
// or behind its surface, and Embree's float error on a long thin facet (a cylinder's, tens of
// ulps) cannot make it hit the surface it starts from. Both peers then start at t = 0.
BenchRays makeBenchRays(const World& world, const CameraDesc& camera, int width, int height, std::uint64_t seed);

// Rounds every triangle vertex, sphere centre and radius, and plane point to float, so that
// the World raygrid builds holds the very geometry Embree (float only) is given. Otherwise a
// long thin triangle (a facet of a tessellated cylinder) tilts when its vertices are rounded,
// and Embree and raygrid no longer intersect the same surfaces.
void roundGeometryToFloat(SceneDesc& desc);

// Turns a triangle's corners cyclically (same triangle, same winding, each vertex keeping its
// normal and texture coordinates) when the angle at vertex 0 is narrow (sine under 1/16), so that
// vertex 0 becomes the corner whose angle has the largest sine. Embree's float Möller–Trumbore
// takes the face normal as the cross product of the two edges at vertex 0; at the 0.4° corner of
// a cylinder facet that product loses 7 bits to cancellation and t moves by up to 1e-6 of the
// facet's length (docs/performance.md, "Agreement"). raygrid's double test
// gives the same answer either way, to rounding.
void putWidestCornerFirst(SceneDesc& desc);

// A ray set cut into packets of image blocks (blockWidth × blockHeight pixels, 4×2 or 4×4), the
// blocks row by row, the pixels of a block row by row: lane k of packet p is ray index[p * lanes
// + k] of the set, or kNoRay where that pixel has no ray of the set (a primary miss leaves its
// shadow and secondary lanes empty). Packets with no ray are left out. Both peers trace these
// very packets; rays and tmax hold each lane's ray (an empty lane repeats the packet's first).
struct BenchPackets {
  static constexpr std::uint32_t kNoRay = 0xffffffffu;
  int blockWidth = 4, blockHeight = 2;
  std::vector<std::uint32_t> index;
  std::vector<Ray> rays;
  std::vector<double> tmax;
  std::size_t lanes() const { return std::size_t(blockWidth) * std::size_t(blockHeight); }
  std::size_t packets() const { return index.size() / lanes(); }
  // Lanes [first, first + count) of packet p as a bit mask (bit k: lane first + k has a ray).
  unsigned mask(std::size_t p, std::size_t first, std::size_t count) const;
};
BenchPackets makeBenchPackets(const BenchRaySet& set, int width, int height, int blockWidth, int blockHeight);

// Results of tracing one set: t of the nearest hit (kInfinity for a miss), or, for shadow
// sets, 1 for occluded and kInfinity for unoccluded.
using BenchResults = std::vector<double>;

// Rays on which two results disagree: hit against miss, or t differing by more than `relative`
// of the larger one.
std::size_t countDisagreements(const BenchResults& a, const BenchResults& b, double relative = 1e-4);

// Which peer is wrong on the rays where they disagree, by the same rule against the World's
// double-precision brute force (every primitive tested). Brute force costs a pass over the
// scene per ray, so only the first `limit` disagreeing rays are judged.
struct BenchArbitration {
  std::size_t judged = 0;        // disagreeing rays checked against the brute force
  std::size_t raygridWrong = 0;  // of those, raygrid differs from the brute force
  std::size_t peerWrong = 0;     // of those, the peer differs from the brute force
};
BenchArbitration arbitrate(const World& world, const BenchRaySet& set, const BenchResults& ours,
                           const BenchResults& theirs, std::size_t limit);

// Machine description for the report: CPU model from /proc/cpuinfo, the hardware threads and
// the load averages of /proc/loadavg ("1 min, 5 min, 15 min", or "unknown").
std::string cpuModel();
int hardwareThreads();
std::string loadAverage();

}  // namespace raygrid
