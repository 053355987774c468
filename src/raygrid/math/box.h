// Axis-aligned bounding box with the slab test used by the grid entry and by tests.
// An empty box has lo > hi so that extending it by any point gives that point.
#pragma once

#include <utility>

#include "raygrid/math/ray.h"

namespace raygrid {

struct Box {
  Vec3 lo{kInfinity, kInfinity, kInfinity};
  Vec3 hi{-kInfinity, -kInfinity, -kInfinity};

  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  void extend(const Vec3& p) {
    lo = vmin(lo, p);
    hi = vmax(hi, p);
  }
  void extend(const Box& b) {
    lo = vmin(lo, b.lo);
    hi = vmax(hi, b.hi);
  }
  Vec3 size() const { return hi - lo; }
  Vec3 center() const { return (lo + hi) * 0.5; }
  bool contains(const Vec3& p) const {
    return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
  }
  bool overlaps(const Box& b) const {
    return lo.x <= b.hi.x && hi.x >= b.lo.x && lo.y <= b.hi.y && hi.y >= b.lo.y && lo.z <= b.hi.z && hi.z >= b.lo.z;
  }

  // Parametric interval [t0, t1] of the ray inside the box clipped to [tmin, tmax];
  // returns false when it is empty. Handles zero direction components through IEEE infinities.
  bool clip(const Ray& r, double tmin, double tmax, double& t0, double& t1) const {
    t0 = tmin;
    t1 = tmax;
    for (int a = 0; a < 3; ++a) {
      const double inv = 1.0 / r.dir[a];
      double tn = (lo[a] - r.origin[a]) * inv;
      double tf = (hi[a] - r.origin[a]) * inv;
      if (tn > tf) std::swap(tn, tf);
      // NaN (0 * inf when the origin lies on a slab plane) must not widen the interval.
      if (tn > t0) t0 = tn;
      if (tf < t1) t1 = tf;
      if (t0 > t1) return false;
    }
    return true;
  }
};

}  // namespace raygrid
