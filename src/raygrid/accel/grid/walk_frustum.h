// Packets of 8 or 16 coherent rays walked through both grid levels as one frustum, slice by slice,
// each ray in a lane of AVX-512 doubles. Private to the accel layer: called by walk_packet.cpp.
#pragma once

#include <cstddef>
#include <cstdint>

namespace raygrid::frustum {

// This header is also compiled for AVX-512 in walk_frustum.cpp, which therefore includes nothing
// with inline functions (an AVX-512 copy of one could stand in for the baseline copy elsewhere):
// what the walk reads of the grid is handed over as plain data.

// GridTopCell's layout (walk_packet.cpp checks it).
struct TopCell {
  std::uint32_t firstLeaf;
  std::uint8_t n[3];
  std::uint8_t box[6];
};

// A sphere reference's test for ray k of the packet, t in (0, limit): intersectSphere, in baseline
// code (spheres are tested in lanes only to leave out rays whose line misses them).
using SphereTest = bool (*)(const void* context, std::uint32_t index, int k, double limit, double& t);

struct View {
  double lo[3], hi[3], cs[3], ics[3];  // the top level's box, cell size and its reciprocal
  int n[3];
  bool empty;                     // no reference in any top cell: only the outliers are tested
  const std::uint8_t* distances;  // the eight octants' fields, octant-major
  std::size_t cellCount;
  const TopCell* cells;
  const std::uint32_t* leafOffsets;  // Grid::Leaves
  const std::uint32_t* leafRefs;
  const std::uint32_t* outliers;
  std::size_t outlierCount;
  const double* triangles;  // nine doubles each: p0, e1, e2 (Triangle's layout)
  double frameGrowth[3], boxStep[3];
  SphereTest sphere;
  const void* sphereContext;
  // The spheres as Sphere lays them out (walk_packet.cpp checks it), `sphereStride` doubles
  // apart: centre at 0–2, radius at 3, then the bytes `ellipsoid` and `cone`. A round sphere's
  // rays go through the lane filter of sphere_disc_lanes.h before the test above.
  const double* spheres;
  std::size_t sphereStride;
};

constexpr int kMaxRays = 16;

// The packet's rays lane by lane: each row kMaxRays doubles, 64-byte aligned. Every ray of `todo`
// is finite with tmax > 0; lanes outside it hold anything (the walk masks them; their answers
// are not written).
struct Rays {
  const double* o[3];
  const double* d[3];
  const double* tmax;
  unsigned todo = 0;
};

// Lane k's answer where bit k of `found` is set: the nearest hit's t, u, v and reference (the
// grid's 32-bit form, without the multi-cell bit); occluded() sets only `found`.
struct Answers {
  alignas(64) double t[kMaxRays];
  alignas(64) double u[kMaxRays];
  alignas(64) double v[kMaxRays];
  std::uint32_t ref[kMaxRays];
  unsigned found = 0;
  std::uint64_t cells = 0, tests = 0;
};

// Whether the processor has AVX-512 F, DQ and VL, which walk_frustum.cpp is compiled for.
bool available();

// The packet of `width` rays (8 or 16) with the answers of Grid::intersect / Grid::occluded for
// every ray of rays.todo, bit for bit. False, with nothing written, when the packet cannot be
// walked as one (its rays' directions in different octants, or one of them parallel to the
// slices): the caller answers it otherwise.
bool intersect(const View& g, int width, const Rays& rays, Answers& out);
bool occluded(const View& g, int width, const Rays& rays, Answers& out);

}  // namespace raygrid::frustum
