// Four triangles laid out lane by lane as a block, as the grid's leaf blocks hold them: the
// block tests' input.
#pragma once

#include "raygrid/geometry/triangle.h"
#include "raygrid/geometry/triangle_quad.h"

namespace raygrid {

inline TriangleQuad quadOf(const Triangle (&t)[4]) {
  TriangleQuad q;
  for (int k = 0; k < 4; ++k)
    for (int a = 0; a < 3; ++a) {
      q.e1[a][k] = t[k].e1[a];
      q.e2[a][k] = t[k].e2[a];
      q.p0[a][k] = t[k].p0[a];
    }
  return q;
}

}  // namespace raygrid
