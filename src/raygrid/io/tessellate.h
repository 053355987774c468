// Turns the .ray solids that raygrid does not intersect exactly (boxes, cylinders, cones) into
// triangles in the shape's local space, with smooth side normals and texture coordinates.
#pragma once

#include <vector>

#include "raygrid/math/vec3.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

// Segments around a round solid: at 128 the chord's gap to the true circle is 0.03 % of the
// radius, under half a pixel for a silhouette 1024 pixels across.
inline constexpr int kRoundSegments = 128;

// A right circular solid: the axis runs from base = center − axis·halfLength to
// top = center + axis·halfLength. axis must be a unit vector.
struct RoundSolid {
  Vec3 center;
  Vec3 axis{0, 1, 0};
  double radius = 1;
  double halfLength = 1;
};

// Axis-aligned box given by its centre and full side lengths: 12 triangles, flat normals,
// each face mapped to the whole texture.
void tessellateBox(const Vec3& center, const Vec3& size, int material, std::vector<TriangleDesc>& out);

// Closed cylinder: side with normals of the true surface, and two flat caps.
void tessellateCylinder(const RoundSolid& solid, int material, std::vector<TriangleDesc>& out,
                        int segments = kRoundSegments);

// Closed cone with its apex at the top: side with normals of the true surface, flat base.
void tessellateCone(const RoundSolid& solid, int material, std::vector<TriangleDesc>& out,
                    int segments = kRoundSegments);

}  // namespace raygrid
