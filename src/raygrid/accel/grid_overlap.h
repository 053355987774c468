// Conservative primitive–cell overlap tests used to bin triangles and spheres into grid cells.
// A false "overlaps" costs a wasted test; a false "misses" loses hits, so every test errs wide.
#pragma once

#include <algorithm>
#include <cmath>

#include "raygrid/geometry/sphere.h"
#include "raygrid/geometry/triangle.h"
#include "raygrid/math/box.h"

namespace raygrid {

// Separating-axis test of a triangle against an axis-aligned box given by its centre and
// half-size (Akenine-Möller's formulation: the box's three face normals, the triangle's normal
// and the nine edge × axis cross products). The box axes are assumed already checked by the
// caller, which only visits cells overlapping the triangle's bounding box. Degenerate triangles
// (a segment, a point) have zero normal and zero cross products for their parallel axes; those
// axes then separate nothing, and the remaining ones are still valid separating axes.
inline bool triangleOverlapsBoxSat(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& centre, const Vec3& half) {
  const Vec3 v0 = a - centre, v1 = b - centre, v2 = c - centre;
  const Vec3 f[3] = {v1 - v0, v2 - v1, v0 - v2};
  // The triangle's plane against the box: the box's projected radius on n against n·v0.
  const Vec3 n = cross(f[0], f[1]);
  const double planeRadius = half.x * std::abs(n.x) + half.y * std::abs(n.y) + half.z * std::abs(n.z);
  if (std::abs(dot(n, v0)) > planeRadius) return false;
  for (int e = 0; e < 3; ++e) {
    const Vec3& fe = f[e];
    // axis = unit(x) × fe = (0, -fe.z, fe.y); and likewise for y and z, written out.
    const Vec3 axes[3] = {{0, -fe.z, fe.y}, {fe.z, 0, -fe.x}, {-fe.y, fe.x, 0}};
    for (const Vec3& ax : axes) {
      const double p0 = dot(ax, v0), p1 = dot(ax, v1), p2 = dot(ax, v2);
      const double r = half.x * std::abs(ax.x) + half.y * std::abs(ax.y) + half.z * std::abs(ax.z);
      if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
    }
  }
  return true;
}

// The separating-axis test above, for one triangle against many boxes of the same half-size:
// the triangle's axes and its projections on them are computed once, relative to a nearby
// origin, and each box then costs a projection of its centre on each axis. Its rounding differs
// from the exact test's, so it answers kOverlaps or kSeparate only when every axis clears the
// exact test's threshold by `slack` (far more than either test's rounding error), and kUnsure,
// leaving the exact test to decide, otherwise. So it never contradicts the exact test.
class TriangleBoxSieve {
 public:
  enum Verdict { kSeparate, kOverlaps, kUnsure };

  // scale bounds every coordinate of the triangle and of the box centres relative to origin.
  TriangleBoxSieve(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& origin, const Vec3& half, double scale) {
    const Vec3 v[3] = {a - origin, b - origin, c - origin};
    const Vec3 f[3] = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
    // The rounding error of both tests is some 100 ulps of scale² per edge axis and scale³ for
    // the plane; 1e-10 leaves a factor of 10⁴ to spare and is still far below the margin.
    const double edgeSlack = 1e-10 * scale * scale;
    m_normal = cross(f[0], f[1]);
    const double np = dot(m_normal, v[0]), nr = dot(half, vabs(m_normal)), planeSlack = 1e-10 * scale * scale * scale;
    m_plane = {np - nr - planeSlack, np - nr + planeSlack, np + nr - planeSlack, np + nr + planeSlack};
    const Vec3 vertex[3] = {a, b, c};
    for (int e = 0; e < 3; ++e) {
      const Vec3& fe = f[e];
      const Vec3 axes[3] = {{0, -fe.z, fe.y}, {fe.z, 0, -fe.x}, {-fe.y, fe.x, 0}};
      for (int j = 0; j < 3; ++j) {
        const Vec3& ax = axes[j];
        if (alongAxis(vertex[e], vertex[(e + 1) % 3], j)) {
          // The exact test's axis is exactly zero too, and a zero axis separates nothing.
          m_axis[3 * e + j] = Vec3(0);
          m_range[3 * e + j] = {-kInfinity, -kInfinity, kInfinity, kInfinity};
          continue;
        }
        // The edge's own two vertices project alike; the third one is the other end.
        const double p0 = dot(ax, v[e]), p1 = dot(ax, v[(e + 2) % 3]);
        const double lo = std::min(p0, p1), hi = std::max(p0, p1), r = dot(half, vabs(ax));
        m_axis[3 * e + j] = ax;
        m_range[3 * e + j] = {lo - r - edgeSlack, lo - r + edgeSlack, hi + r - edgeSlack, hi + r + edgeSlack};
      }
    }
  }

  // For a box whose centre is `centre` relative to the origin.
  Verdict classify(const Vec3& centre) const {
    bool sure = inside(dot(m_normal, centre), m_plane);
    if (!sure && outside(dot(m_normal, centre), m_plane)) return kSeparate;
    for (int k = 0; k < 9; ++k) {
      const double t = dot(m_axis[k], centre);
      if (outside(t, m_range[k])) return kSeparate;
      sure = sure && inside(t, m_range[k]);
    }
    return sure ? kOverlaps : kUnsure;
  }

 private:
  // Where the box centre's projection may lie for the projections to meet: surely outside below
  // lo[0] or above hi[1], surely inside between lo[1] and hi[0].
  struct Range {
    double lo[2], hi[2];
    Range() = default;
    Range(double l0, double l1, double h0, double h1) : lo{l0, l1}, hi{h0, h1} {}
  };
  // Whether p and q differ only along axis j, so that the edge's cross product with it is zero.
  static bool alongAxis(const Vec3& p, const Vec3& q, int j) {
    return (j == 0 || p.x == q.x) && (j == 1 || p.y == q.y) && (j == 2 || p.z == q.z);
  }
  static bool outside(double t, const Range& r) { return t < r.lo[0] || t > r.hi[1]; }
  static bool inside(double t, const Range& r) { return t > r.lo[1] && t < r.hi[0]; }

  Vec3 m_normal;
  Range m_plane;
  Vec3 m_axis[9];
  Range m_range[9];
};

// Sphere against a box: the squared distance from the centre to the box against the radius.
inline bool sphereOverlapsBox(const Vec3& centre, double radius, const Box& box) {
  double d2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = std::max({box.lo[a] - centre[a], 0.0, centre[a] - box.hi[a]});
    d2 += d * d;
  }
  return d2 <= radius * radius;
}

// Radius of a sphere that surely contains the ellipsoid: radius times the Frobenius norm of
// the linear part, an upper bound of its largest singular value.
inline double boundingRadius(const Sphere& s) {
  if (!s.ellipsoid) return s.radius;
  double f = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) f += s.linear[i][j] * s.linear[i][j];
  return s.radius * std::sqrt(f);
}

}  // namespace raygrid
