#include "raygrid/io/polygon_triangulation.h"

#include <cmath>

namespace raygrid {
namespace {

struct Point2 {
  double x, y;
};

// Twice the signed area of (a, b, c): positive when they turn counter-clockwise.
double area2(const Point2& a, const Point2& b, const Point2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

double distance2d(const Point2& a, const Point2& b) { return std::hypot(b.x - a.x, b.y - a.y); }

// Inclusive of the boundary: a vertex touching the candidate diagonal blocks the ear, since
// clipping there would leave the rest of the polygon pinched.
bool insideTriangle(const Point2& p, const Point2& a, const Point2& b, const Point2& c) {
  return area2(a, b, p) >= 0 && area2(b, c, p) >= 0 && area2(c, a, p) >= 0;
}

// sin of the turning angle below which a corner counts as straight. The SPD prints 6
// significant digits, so truly collinear corners come out with |sin| near 1e-7 or less.
constexpr double kCollinearSin = 1e-9;

}  // namespace

Vec3 newellNormal(std::span<const Vec3> v) {
  Vec3 n;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec3& a = v[i];
    const Vec3& b = v[(i + 1) % v.size()];
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return n;
}

std::vector<std::array<int, 3>> triangulatePolygon(std::span<const Vec3> vertices) {
  std::vector<std::array<int, 3>> out;
  const int n = static_cast<int>(vertices.size());
  if (n < 3) return out;
  if (n == 3) {
    out.push_back({0, 1, 2});
    return out;
  }

  // Project onto the plane of the largest normal component, oriented so that the polygon runs
  // counter-clockwise in 2D whatever its winding in 3D.
  const Vec3 normal = newellNormal(vertices);
  Vec3 lo = vertices[0], hi = vertices[0];
  for (const Vec3& p : vertices) lo = vmin(lo, p), hi = vmax(hi, p);
  const double extent = maxComponent(hi - lo);
  if (!(length(normal) > 1e-14 * extent * extent)) return out;
  const Vec3 an = vabs(normal);
  const int k = an.x >= an.y && an.x >= an.z ? 0 : (an.y >= an.z ? 1 : 2);
  int iu = (k + 1) % 3, iv = (k + 2) % 3;
  if (normal[k] < 0) std::swap(iu, iv);

  // The working polygon: a ring over the kept vertices, without repeats of the previous one.
  std::vector<int> index;
  std::vector<Point2> p;
  index.reserve(vertices.size());
  p.reserve(vertices.size());
  for (int i = 0; i < n; ++i) {
    const Point2 q{vertices[i][iu], vertices[i][iv]};
    if (!p.empty() && q.x == p.back().x && q.y == p.back().y) continue;
    index.push_back(i);
    p.push_back(q);
  }
  while (p.size() > 1 && p.front().x == p.back().x && p.front().y == p.back().y) {
    p.pop_back();
    index.pop_back();
  }
  int m = static_cast<int>(p.size());
  if (m < 3) return out;
  std::vector<int> prev(m), next(m);
  for (int i = 0; i < m; ++i) {
    prev[i] = (i + m - 1) % m;
    next[i] = (i + 1) % m;
  }
  auto unlink = [&](int i) {
    next[prev[i]] = next[i];
    prev[next[i]] = prev[i];
    --m;
  };
  auto emit = [&](int a, int b, int c) { out.push_back({index[a], index[b], index[c]}); };
  auto isStraight = [&](int a, int b, int c, double s) {
    return std::abs(s) <= kCollinearSin * distance2d(p[a], p[b]) * distance2d(p[b], p[c]);
  };
  auto isEar = [&](int a, int b, int c) {
    for (int j = next[c]; j != a; j = next[j]) {
      const Point2& q = p[j];
      const bool onCorner =
          (q.x == p[a].x && q.y == p[a].y) || (q.x == p[b].x && q.y == p[b].y) || (q.x == p[c].x && q.y == p[c].y);
      if (!onCorner && insideTriangle(q, p[a], p[b], p[c])) return false;
    }
    return true;
  };

  // A straight corner (180°, or a zero-width spike) is never an ear, but it stays: once its
  // neighbours change it becomes an ordinary corner, which keeps the count at n − 2 and puts no
  // vertex in the middle of another triangle's edge. Only when nothing else is left to clip is
  // one dropped.
  int cur = 0;
  int misses = 0;  // candidates looked at since the last change: a full round means no ear
  while (m > 3) {
    const int a = prev[cur], c = next[cur];
    const double s = area2(p[a], p[cur], p[c]);
    if (s > 0 && !isStraight(a, cur, c, s) && isEar(a, cur, c)) {
      emit(a, cur, c);
      unlink(cur);
      cur = c;
      misses = 0;
    } else if (++misses > m) {
      // No ear: drop a straight corner if there is one, else the polygon is not simple (or
      // rounding made it look so): clip the most convex corner so that the loop still ends.
      int best = cur, straight = -1;
      double bestS = -INFINITY;
      int j = cur;
      do {
        const double sj = area2(p[prev[j]], p[j], p[next[j]]);
        if (isStraight(prev[j], j, next[j], sj))
          straight = j;
        else if (sj > bestS)
          bestS = sj, best = j;
        j = next[j];
      } while (j != cur);
      if (straight >= 0) {
        best = straight;
      } else if (bestS > 0) {
        emit(prev[best], best, next[best]);
      }
      cur = next[best];
      unlink(best);
      misses = 0;
    } else {
      cur = c;
    }
  }
  const int a = prev[cur], c = next[cur];
  const double s = area2(p[a], p[cur], p[c]);
  if (s > 0 && !isStraight(a, cur, c, s)) emit(a, cur, c);
  return out;
}

}  // namespace raygrid
