// A geometric ray: origin, direction (not necessarily unit length) and the hit record.
// The hit is deliberately tiny (t, primitive, u, v); shading data is derived later, once.
#pragma once

#include <cstdint>
#include <limits>

#include "raygrid/math/vec3.h"

namespace raygrid {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct Ray {
  Vec3 origin;
  Vec3 dir;
  constexpr Vec3 at(double t) const { return origin + dir * t; }
};

enum class PrimKind : std::uint8_t { Triangle = 0, Sphere = 1, Plane = 2 };

// Reference to one primitive of a World: the kind and the index into that kind's array.
struct PrimRef {
  PrimKind kind = PrimKind::Triangle;
  std::uint32_t index = 0;
  constexpr bool operator==(const PrimRef&) const = default;
};

// Nearest intersection found. For triangles u, v are the Möller–Trumbore barycentrics
// (weights of vertices 1 and 2); for spheres and planes they are unused.
struct Hit {
  double t = kInfinity;
  PrimRef prim;
  double u = 0, v = 0;
};

}  // namespace raygrid
