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

// One kind of ray, all with t in (tnear, tmax). Shadow sets are answered with occluded(), the
// others with intersect(). tnear is 0 for raygrid; the Embree peer gets embreeTnear instead
// (see makeBenchRays).
struct BenchRaySet {
  BenchRayKind kind = BenchRayKind::Primary;
  std::vector<Ray> rays;
  std::vector<double> tmax;
  std::vector<double> embreeTnear;
  std::size_t size() const { return rays.size(); }
};

struct BenchRays {
  BenchRaySet primary, shadow, secondary;
  std::string lightNote;  // which light the shadow rays go to, or why there are none
};

// Builds the three sets from a width×height image of `camera` over `world`. Shadow and
// secondary rays start at World::surface of raygrid's primary hit, pushed off by
// offsetRayOrigin; secondary directions are cosine-distributed about the normal facing the
// eye, from the random stream (seed, pixel). Parallel (TBB) but deterministic.
//
// Embree works in float: an origin pushed off by raygrid's 2^-32 relative offset is, in float,
// on the surface, and Embree would hit its own surface at t ≈ 0. Its rays therefore get
// tnear = 2^-16 of the origin's magnitude over the direction's length, hundreds of float ulps
// (the float analogue of what the double offset does for raygrid).
BenchRays makeBenchRays(const World& world, const CameraDesc& camera, int width, int height, std::uint64_t seed);

// Results of tracing one set: t of the nearest hit (kInfinity for a miss), or, for shadow
// sets, 1 for occluded and kInfinity for unoccluded.
using BenchResults = std::vector<double>;

// Rays on which two results disagree: hit against miss, or t differing by more than `relative`
// of the larger one.
std::size_t countDisagreements(const BenchResults& a, const BenchResults& b, double relative = 1e-4);

// Machine description for the report: CPU model from /proc/cpuinfo and the hardware threads.
std::string cpuModel();
int hardwareThreads();

}  // namespace raygrid
