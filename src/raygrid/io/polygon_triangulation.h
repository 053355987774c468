// Splitting planar polygons into triangles by ear clipping, for readers whose formats allow
// concave faces (NFF's gear faces are concave 144-gons, OBJ faces may be concave too).
#pragma once

#include <array>
#include <span>
#include <vector>

#include "raygrid/math/vec3.h"

namespace raygrid {

// Triangulates a simple planar polygon, convex or concave, given in order (either winding).
// Returns index triples into `vertices`, each wound like the polygon so that face normals agree
// with the polygon's (Newell) normal. A polygon of n distinct vertices gives n − 2 triangles of
// non-zero area, also when some vertices lie on a straight line between their neighbours (those
// are kept, so that no vertex ends up inside another triangle's edge). Repeated consecutive
// vertices are merged first; a degenerate polygon (no area) gives no triangles. Self-intersecting input still
// terminates and covers the polygon's outline as well as ear clipping can; the result is then unspecified.
std::vector<std::array<int, 3>> triangulatePolygon(std::span<const Vec3> vertices);

// The polygon's (unnormalized) Newell normal: its length is twice the polygon's area.
Vec3 newellNormal(std::span<const Vec3> vertices);

}  // namespace raygrid
