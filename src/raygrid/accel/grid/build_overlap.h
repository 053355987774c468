// Conservative primitive–cell overlap tests used to bin triangles and spheres into grid cells.
// A false "overlaps" costs a wasted test; a false "misses" loses hits, so every test errs wide.
#pragma once

#include <emmintrin.h>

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
//
// Whether a vertex lies deep inside the box (edgeAxesCannotSeparate below) settles the nine edge
// axes without testing them; the answer is the same bit for bit.
inline bool edgeAxesCannotSeparate(const Vec3 v[3], const Vec3 f[3], const Vec3& half);

inline bool triangleOverlapsBoxSat(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& centre, const Vec3& half) {
  const Vec3 v0 = a - centre, v1 = b - centre, v2 = c - centre;
  const Vec3 f[3] = {v1 - v0, v2 - v1, v0 - v2};
  // The triangle's plane against the box: the box's projected radius on n against n·v0.
  const Vec3 n = cross(f[0], f[1]);
  const double planeRadius = half.x * std::abs(n.x) + half.y * std::abs(n.y) + half.z * std::abs(n.z);
  if (std::abs(dot(n, v0)) > planeRadius) return false;
  const Vec3 v[3] = {v0, v1, v2};
  if (edgeAxesCannotSeparate(v, f, half)) return true;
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

// True only when no edge axis of the test above can separate: some vertex v (relative to the box
// centre, as computed there) lies inside the box by at least d = 1e-12 of its largest half-size
// on every axis. For any axis w, the box's radius is R = Σ half_i·|w_i| and |w·v| ≤ R − d·|w|₁,
// while the computed projections and radius are off by at most 3 ulps of |w|₁·(|v| + half), some
// 10⁻¹⁵ of |w|₁·half: so the vertex's computed projection lies strictly inside the computed
// interval, and the interval of the three vertices' meets it on both sides. Half-sizes outside
// [1e-100, 1e100] and edge components outside [1e-200, 1e100] (other than zero) answer false, so
// that no product underflows or overflows enough to matter.
inline bool edgeAxesCannotSeparate(const Vec3 v[3], const Vec3 f[3], const Vec3& half) {
  const double h = std::max({half.x, half.y, half.z});
  if (!(h >= 1e-100 && h <= 1e100)) return false;
  for (int e = 0; e < 3; ++e)
    for (int i = 0; i < 3; ++i) {
      const double x = std::abs(f[e][i]);
      if (x != 0 && !(x >= 1e-200 && x <= 1e100)) return false;
    }
  const Vec3 inner = half - Vec3(1e-12 * h);
  for (int k = 0; k < 3; ++k)
    if (std::abs(v[k].x) <= inner.x && std::abs(v[k].y) <= inner.y && std::abs(v[k].z) <= inner.z) return true;
  return false;
}

// Component I of v, I known at compile time.
template <int I>
constexpr double componentOf(const Vec3& v) {
  if constexpr (I == 0) return v.x;
  if constexpr (I == 1) return v.y;
  return v.z;
}

// The separating-axis test above, for one triangle against many boxes of the same half-size:
// the triangle's axes and its projections on them are computed once, relative to a nearby
// origin, and each box then costs a projection of its centre on each axis. Its rounding differs
// from the exact test's, so it answers kOverlaps or kSeparate only when every axis clears the
// exact test's threshold by `slack` (far more than either test's rounding error), and kUnsure,
// leaving the exact test to decide, otherwise. So it never contradicts the exact test.
//
// Boxes come in rows along rowAxis(), the triangle normal's largest component: rowSpan() tells
// which boxes of a row classify() can call anything but kSeparate, so that the rest of the row
// is never classified. That saves most of a big triangle's bounding box (a plane crosses a row
// in one or two boxes) and changes no verdict.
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
    const Vec3 an = vabs(m_normal);
    m_rowAxis = an.x >= an.y && an.x >= an.z ? 0 : (an.y >= an.z ? 1 : 2);
    const Vec3 vertex[3] = {a, b, c};
    setEdgeAxes<0>(v, f, vertex, half, edgeSlack);
    setEdgeAxes<1>(v, f, vertex, half, edgeSlack);
    setEdgeAxes<2>(v, f, vertex, half, edgeSlack);
  }

  // For a box whose centre is `centre` relative to the origin.
  Verdict classify(const Vec3& centre) const {
    const double d = dot(m_normal, centre);
    bool sure = inside(d, m_plane.lo[1], m_plane.hi[0]);
    if (!sure && outside(d, m_plane.lo[0], m_plane.hi[1])) return kSeparate;
    if (!edgeAxesMeet<0>(centre, sure) || !edgeAxesMeet<1>(centre, sure) || !edgeAxesMeet<2>(centre, sure))
      return kSeparate;
    return sure ? kOverlaps : kUnsure;
  }

  int rowAxis() const { return m_rowAxis; }

  // For the row of boxes along axis A == rowAxis() whose centres (relative to the origin) share
  // rowCentre's other two coordinates: false when classify() answers kSeparate for every box of
  // the row, else [lo, hi] holds the centre coordinate along A of every box it may not. The
  // edge axes without an A component project the whole row alike, with classify()'s own
  // arithmetic (rowSure: whether they all surely meet); the plane bounds the coordinate, widened
  // by `pad`, which must exceed both rounding errors here and in classify() (a few ulps of the
  // coordinates' magnitude).
  template <int A>
  bool rowSpan(const Vec3& rowCentre, double pad, double& lo, double& hi, bool& rowSure) const {
    rowSure = true;
    if (!edgeAxesMeet<A>(rowCentre, rowSure)) return false;
    lo = -kInfinity;
    hi = kInfinity;
    constexpr int U = A == 0 ? 1 : 0, W = A == 2 ? 1 : 2;
    const double na = componentOf<A>(m_normal);
    if (!(std::abs(na) > 0) || !std::isfinite(na)) return true;  // degenerate: no plane to bound by
    const double rest =
        componentOf<U>(m_normal) * componentOf<U>(rowCentre) + componentOf<W>(m_normal) * componentOf<W>(rowCentre);
    const double t0 = (m_plane.lo[0] - rest) / na, t1 = (m_plane.hi[1] - rest) / na;
    lo = std::min(t0, t1) - pad;
    hi = std::max(t0, t1) + pad;
    if (!(lo <= hi)) {  // NaN: bound nothing
      lo = -kInfinity;
      hi = kInfinity;
    }
    return true;
  }

  // rowSpan() without the plane's bounds: false when the row's edge axes separate every box of
  // it, and rowSure as rowSpan() sets it.
  template <int A>
  bool rowMeets(const Vec3& rowCentre, bool& rowSure) const {
    rowSure = true;
    return edgeAxesMeet<A>(rowCentre, rowSure);
  }

  // classify() for a box of a row along A that rowSpan() (or rowMeets()) kept, without the axes
  // it tested. Its
  // six edge axes go two at a time in SSE2 lanes, with the same products, sum and comparisons as
  // edgeAxesMeet() (so the same verdict) but no branch per axis: this is the binning's most
  // frequent test, and its early exits were unpredictable.
  template <int A>
  Verdict classifyInRow(const Vec3& centre, bool rowSure) const {
    const double d = dot(m_normal, centre);
    if (outside(d, m_plane.lo[0], m_plane.hi[1])) return kSeparate;
    const bool sure = rowSure && inside(d, m_plane.lo[1], m_plane.hi[0]);
    constexpr int U = A == 0 ? 1 : 0, W = A == 2 ? 1 : 2;
    __m128d out = _mm_setzero_pd(), in = _mm_cmpeq_pd(out, out);
    edgeLanesMeet<U>(centre, out, in);
    edgeLanesMeet<W>(centre, out, in);
    if (_mm_movemask_pd(out) != 0) return kSeparate;
    return sure && _mm_movemask_pd(in) == 3 ? kOverlaps : kUnsure;
  }

 private:
  // The three edge axes unit(J) × edge e, lane by lane: each one's two nonzero components (on
  // the two other box axes, ascending), and where the box centre's projection may lie for the
  // projections to meet: surely outside below lo0 or above hi1, surely inside between lo1 and
  // hi0. A fourth lane never separates and always surely meets (zero components, infinite
  // bounds: its projection 0 lies inside), so that classifyInRow() takes them two at a time.
  struct EdgeLanes {
    alignas(16) double cu[4], cw[4], lo0[4], lo1[4], hi0[4], hi1[4];
  };
  struct Range {
    double lo[2], hi[2];
    Range() = default;
    Range(double l0, double l1, double h0, double h1) : lo{l0, l1}, hi{h0, h1} {}
  };
  // The axes unit(J) × edge: (0, -f.z, f.y), (f.z, 0, -f.x), (-f.y, f.x, 0). They have no J
  // component, so of the exact test's three-term dot products only the terms on U < W remain,
  // and adding its zero term changes no value: the projections here are the full products'.
  template <int J>
  void setEdgeAxes(const Vec3 v[3], const Vec3 f[3], const Vec3 vertex[3], const Vec3& half, double slack) {
    constexpr int U = J == 0 ? 1 : 0, W = J == 2 ? 1 : 2;
    EdgeLanes& lanes = m_lanes[J];
    for (int e = 0; e < 3; ++e) {
      const Vec3& fe = f[e];
      const Vec3 &start = vertex[e], &end = vertex[(e + 1) % 3];
      if (componentOf<U>(start) == componentOf<U>(end) && componentOf<W>(start) == componentOf<W>(end)) {
        // The edge runs along axis J: the exact test's axis is exactly zero too, and a zero
        // axis separates nothing.
        lanes.cu[e] = lanes.cw[e] = 0;
        lanes.lo0[e] = lanes.lo1[e] = -kInfinity;
        lanes.hi0[e] = lanes.hi1[e] = kInfinity;
        continue;
      }
      const double cu = J == 0 ? -fe.z : (J == 1 ? fe.z : -fe.y);
      const double cw = J == 0 ? fe.y : (J == 1 ? -fe.x : fe.x);
      // The edge's own two vertices project alike; the third one is the other end.
      const Vec3 &p = v[e], &q = v[(e + 2) % 3];
      const double p0 = cu * componentOf<U>(p) + cw * componentOf<W>(p);
      const double p1 = cu * componentOf<U>(q) + cw * componentOf<W>(q);
      const double lo = std::min(p0, p1), hi = std::max(p0, p1);
      const double r = componentOf<U>(half) * std::abs(cu) + componentOf<W>(half) * std::abs(cw);
      lanes.cu[e] = cu;
      lanes.cw[e] = cw;
      lanes.lo0[e] = lo - r - slack;
      lanes.lo1[e] = lo - r + slack;
      lanes.hi0[e] = hi + r - slack;
      lanes.hi1[e] = hi + r + slack;
    }
    lanes.cu[3] = lanes.cw[3] = 0;
    lanes.lo0[3] = lanes.lo1[3] = -kInfinity;
    lanes.hi0[3] = lanes.hi1[3] = kInfinity;
  }
  // edgeAxesMeet<J>() in lanes: sets out's lanes where an axis surely separates, clears in's
  // where one does not surely meet. NaN compares false either way, as in outside() and inside().
  template <int J>
  void edgeLanesMeet(const Vec3& centre, __m128d& out, __m128d& in) const {
    constexpr int U = J == 0 ? 1 : 0, W = J == 2 ? 1 : 2;
    const __m128d cu = _mm_set1_pd(componentOf<U>(centre)), cw = _mm_set1_pd(componentOf<W>(centre));
    const EdgeLanes& lanes = m_lanes[J];
    for (int k = 0; k < 4; k += 2) {
      const __m128d t =
          _mm_add_pd(_mm_mul_pd(_mm_load_pd(lanes.cu + k), cu), _mm_mul_pd(_mm_load_pd(lanes.cw + k), cw));
      out = _mm_or_pd(
          out, _mm_or_pd(_mm_cmplt_pd(t, _mm_load_pd(lanes.lo0 + k)), _mm_cmpgt_pd(t, _mm_load_pd(lanes.hi1 + k))));
      in = _mm_and_pd(
          in, _mm_and_pd(_mm_cmpgt_pd(t, _mm_load_pd(lanes.lo1 + k)), _mm_cmplt_pd(t, _mm_load_pd(lanes.hi0 + k))));
    }
  }
  // Whether no axis unit(J) × edge surely separates; clears `sure` unless each surely meets.
  template <int J>
  bool edgeAxesMeet(const Vec3& centre, bool& sure) const {
    constexpr int U = J == 0 ? 1 : 0, W = J == 2 ? 1 : 2;
    const double cu = componentOf<U>(centre), cw = componentOf<W>(centre);
    const EdgeLanes& lanes = m_lanes[J];
    for (int e = 0; e < 3; ++e) {
      const double t = lanes.cu[e] * cu + lanes.cw[e] * cw;
      if (outside(t, lanes.lo0[e], lanes.hi1[e])) return false;
      sure = sure && inside(t, lanes.lo1[e], lanes.hi0[e]);
    }
    return true;
  }
  static bool outside(double t, double below, double above) { return t < below || t > above; }
  static bool inside(double t, double above, double below) { return t > above && t < below; }

  Vec3 m_normal;
  Range m_plane;
  EdgeLanes m_lanes[3];  // [box axis j], lane e: unit(j) × edge e
  int m_rowAxis = 0;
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
