#include "raygrid/scene/framing_view.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace raygrid {

namespace {

// Azimuth to the right of +z and elevation above the horizon of the three-quarter view.
constexpr double kAzimuth = 0.55;   // about 32 degrees
constexpr double kElevation = 0.6;  // about 34 degrees

// The unit normal of the plane every triangle lies in, or none when the triangles span space
// (or there are none). The tolerance is relative to the scene's size.
std::optional<Vec3> commonPlaneNormal(const SceneDesc& scene) {
  if (scene.triangles.empty() || !scene.spheres.empty() || !scene.cones.empty()) return std::nullopt;
  const Vec3 origin = scene.triangles[0].v[0].position;
  std::optional<Vec3> normal;
  double extent = 0;
  for (const TriangleDesc& t : scene.triangles)
    for (const VertexDesc& v : t.v) extent = std::max(extent, length(v.position - origin));
  for (const TriangleDesc& t : scene.triangles) {
    const Vec3 n = cross(t.v[1].position - t.v[0].position, t.v[2].position - t.v[0].position);
    if (length(n) > 1e-12 * extent * extent) {
      normal = normalize(n);
      break;
    }
  }
  if (!normal) return std::nullopt;
  const double tolerance = 1e-6 * extent;
  for (const TriangleDesc& t : scene.triangles)
    for (const VertexDesc& v : t.v)
      if (std::abs(dot(v.position - origin, *normal)) > tolerance) return std::nullopt;
  return normal;
}

CameraDesc looking(const Vec3& towardsEye) {
  CameraDesc c;
  c.dir = -towardsEye;
  // Straight down or up (a flat scene facing y), y cannot be up: the picture's top is then -z.
  c.up = std::abs(towardsEye.y) > 0.999 ? Vec3(0, 0, -1) : Vec3(0, 1, 0);
  return c;
}

}  // namespace

CameraDesc threeQuarterView() {
  const Vec3 towardsEye(std::sin(kAzimuth) * std::cos(kElevation), std::sin(kElevation),
                        std::cos(kAzimuth) * std::cos(kElevation));
  return looking(towardsEye);
}

CameraDesc framingView(const SceneDesc& scene) {
  const CameraDesc view = threeQuarterView();
  const std::optional<Vec3> plane = commonPlaneNormal(scene);
  if (!plane) return view;
  const Vec3 towardsEye = -view.dir;
  // The side of the plane the three-quarter eye is on.
  const Vec3 n = dot(towardsEye, *plane) < 0 ? -*plane : *plane;
  const double sinElevation = dot(towardsEye, n);
  if (sinElevation >= std::sin(kMinFlatElevation)) return view;
  // Keep the eye's direction within the plane, lift it to the least elevation.
  const Vec3 along = normalize(towardsEye - n * sinElevation);
  return looking(normalize(n * std::sin(kMinFlatElevation) + along * std::cos(kMinFlatElevation)));
}

}  // namespace raygrid
