// The float filter's inputs, in baseline code: the ray and the blocks rounded to float, their
// bounds rounded up.
#include "raygrid/geometry/triangle_filter.h"

#include <algorithm>
#include <cmath>

namespace raygrid {

namespace {

// The nearest float at or above x.
float roundUp(double x) {
  float f = float(x);
  if (double(f) < x) f = std::nextafter(f, __builtin_inff());
  return f;
}

}  // namespace

FilterRay makeFilterRay(const double origin[3], const double dir[3]) {
  FilterRay r;
  for (int a = 0; a < 3; ++a) {
    r.origin[a] = float(origin[a]);
    r.dir[a] = float(dir[a]);
  }
  const double d = std::max({std::fabs(dir[0]), std::fabs(dir[1]), std::fabs(dir[2])});
  const double o = std::max({std::fabs(origin[0]), std::fabs(origin[1]), std::fabs(origin[2])});
  // Rounded up without nextafter (per ray, it cost as much as the filter saved): float(x) is at
  // least x (1 − 2⁻²⁴), so float(x) (1 + 2⁻²²), rounded once more, is above x.
  r.errDir = float(double(kFilterErrorScale) * d) * (1.0f + 0x1.0p-22f);
  r.originReach = float(o) * (1.0f + 0x1.0p-22f);
  // Below 2⁻¹⁰⁰ float's underflow could outgrow the relative bound; NaN fails every comparison.
  r.use = d >= 0x1.0p-100 && d <= kFilterRange && o <= kFilterRange;
  return r;
}

void fillTriangleQuadFloat(const TriangleQuad& q, TriangleQuadFloat& f) {
  for (int k = 0; k < 4; ++k) {
    double edge = 0, reach = 0;
    for (int a = 0; a < 3; ++a) {
      f.e1[a][k] = float(q.e1[a][k]);
      f.e2[a][k] = float(q.e2[a][k]);
      f.p0[a][k] = float(q.p0[a][k]);
      edge = std::max({edge, std::fabs(q.e1[a][k]), std::fabs(q.e2[a][k])});
      reach = std::max(reach, std::fabs(q.p0[a][k]));
    }
    // Out of range (or NaN): an infinite bound, so that the lane always passes.
    const bool inRange = edge <= kFilterRange && reach <= kFilterRange;
    f.edge[k] = inRange ? roundUp(edge) : __builtin_inff();
    f.reach[k] = inRange ? roundUp(reach) : __builtin_inff();
  }
}

}  // namespace raygrid
