// Generated scenes and ray sets for the grid tests and the grid benchmark (bench/grid_bench.cpp).
// Deterministic: everything is drawn from counter-based random streams keyed by a seed.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "raygrid/geometry/sphere.h"
#include "raygrid/geometry/triangle.h"
#include "raygrid/math/box.h"
#include "raygrid/math/random.h"
#include "raygrid/math/sampling.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid::testing {

struct GeneratedScene {
  std::string name;
  std::vector<Triangle> triangles;
  std::vector<Sphere> spheres;

  Box bounds() const {
    Box b;
    for (const auto& t : triangles) b.extend(t.bounds());
    for (const auto& s : spheres) b.extend(s.bounds());
    return b;
  }
};

// Draws uniform numbers from one stream, dimension after dimension.
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : m_stream(RandomStream::make(seed, 0, 0, 0)) {}
  double uniform() { return m_stream.uniform(m_next++); }
  double range(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  Vec3 inBox(const Box& b) { return {range(b.lo.x, b.hi.x), range(b.lo.y, b.hi.y), range(b.lo.z, b.hi.z)}; }
  Vec3 direction() { return sampleSphereUniform(uniform(), uniform()); }

 private:
  RandomStream m_stream;
  std::uint32_t m_next = 0;
};

// n triangles with vertices near a random centre in the unit cube, edge length about `size`.
inline GeneratedScene randomTriangles(int n, double size, std::uint64_t seed) {
  GeneratedScene s{"random-triangles", {}, {}};
  Draw d(seed);
  const Box unit{{0, 0, 0}, {1, 1, 1}};
  for (int i = 0; i < n; ++i) {
    const Vec3 c = d.inBox(unit);
    s.triangles.push_back(
        Triangle::fromVertices(c + d.direction() * size, c + d.direction() * size, c + d.direction() * size));
  }
  return s;
}

// A closed tessellated sphere (latitude–longitude), optionally bumped: a dense mesh.
inline void addMeshSphere(GeneratedScene& s, const Vec3& centre, double radius, int rings, int segments,
                          double bump = 0) {
  auto point = [&](int i, int j) {
    const double theta = std::numbers::pi * i / rings, phi = 2 * std::numbers::pi * j / segments;
    const double r = radius * (1 + bump * std::sin(5 * theta) * std::cos(7 * phi));
    return centre + Vec3{std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)} * r;
  };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const Vec3 a = point(i, j), b = point(i + 1, j), c = point(i + 1, j + 1), e = point(i, j + 1);
      if (i != rings - 1) s.triangles.push_back(Triangle::fromVertices(a, b, c));
      if (i != 0) s.triangles.push_back(Triangle::fromVertices(a, c, e));
    }
}

inline GeneratedScene denseMesh(int rings, std::uint64_t) {
  GeneratedScene s{"dense-mesh", {}, {}};
  addMeshSphere(s, {0, 0, 0}, 1, rings, 2 * rings, 0.15);
  return s;
}

// A small dense object on a floor thousands of times larger: the classic uniform-grid trap.
inline GeneratedScene teapotInStadium(int rings, double floorHalf) {
  GeneratedScene s{"teapot-in-stadium", {}, {}};
  addMeshSphere(s, {0, 1, 0}, 1, rings, 2 * rings, 0.1);
  const double h = floorHalf;
  s.triangles.push_back(Triangle::fromVertices({-h, 0, -h}, {h, 0, -h}, {h, 0, h}));
  s.triangles.push_back(Triangle::fromVertices({-h, 0, -h}, {h, 0, h}, {-h, 0, h}));
  return s;
}

// n spheres (every fourth an ellipsoid) of radius about `radius` in the unit cube.
inline GeneratedScene randomSpheres(int n, double radius, std::uint64_t seed) {
  GeneratedScene s{"random-spheres", {}, {}};
  Draw d(seed);
  const Box unit{{0, 0, 0}, {1, 1, 1}};
  for (int i = 0; i < n; ++i) {
    Sphere sp;
    sp.center = d.inBox(unit);
    sp.radius = radius * d.range(0.2, 1.0);
    if (i % 4 == 3) {
      sp.ellipsoid = true;
      const double sx = d.range(0.3, 2), sy = d.range(0.3, 2), shear = d.range(-0.5, 0.5);
      const double l[3][3] = {{sx, shear, 0}, {0, sy, 0}, {0, 0, 1}};
      const double det = sx * sy;
      const double inv[3][3] = {{1 / sx, -shear / det, 0}, {0, 1 / sy, 0}, {0, 0, 1}};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
          sp.linear[r][c] = l[r][c];
          sp.inv[r][c] = inv[r][c];
        }
    }
    s.spheres.push_back(sp);
  }
  return s;
}

// Open cones and cylinders in the spheres' slot (sphere.h): short and long, thin and wide, pointed
// at either end, in every direction, among a few spheres and triangles.
inline GeneratedScene randomCones(int n, std::uint64_t seed) {
  GeneratedScene s = randomTriangles(n / 4, 0.05, seed);
  s.name = "random-cones";
  for (const Sphere& sp : randomSpheres(n / 4, 0.05, seed + 1).spheres) s.spheres.push_back(sp);
  Draw d(seed + 2);
  const Box unit{{0, 0, 0}, {1, 1, 1}};
  for (int i = 0; i < n; ++i) {
    const Vec3 base = d.inBox(unit);
    const double length = i % 5 == 0 ? d.range(0.3, 0.9) : d.range(0.02, 0.2);
    const Vec3 apex = base + d.direction() * length;
    double r0 = d.range(0.002, 0.05), r1 = i % 3 == 0 ? r0 : d.range(0.0, 0.05);
    if (i % 7 == 0) std::swap(r0, r1);
    if (i % 11 == 0) r1 = 0;
    Sphere sp;
    sp.setCone(Cone::fromEnds(base, r0, apex, r1));
    s.spheres.push_back(sp);
  }
  return s;
}

// Everything awkward at once: huge triangles across the scene, zero-area ones (collinear and
// single-point), a flat quad, a far-away sphere, spheres and small triangles.
inline GeneratedScene awkwardMix(std::uint64_t seed) {
  GeneratedScene s = randomTriangles(300, 0.05, seed);
  s.name = "awkward-mix";
  Draw d(seed + 1);
  s.triangles.push_back(Triangle::fromVertices({-2, -2, 0.5}, {3, -2, 0.4}, {0.5, 3, 0.6}));
  s.triangles.push_back(Triangle::fromVertices({-1, 0, -1}, {2, 1, 2}, {0, 2, 1}));
  s.triangles.push_back(Triangle::fromVertices({0.2, 0.2, 0.2}, {0.4, 0.4, 0.4}, {0.8, 0.8, 0.8}));
  s.triangles.push_back(Triangle::fromVertices({0.3, 0.6, 0.1}, {0.3, 0.6, 0.1}, {0.3, 0.6, 0.1}));
  s.triangles.push_back(Triangle::fromVertices({0, 0.25, 0}, {1, 0.25, 0}, {1, 0.25, 1}));
  s.triangles.push_back(Triangle::fromVertices({0, 0.25, 0}, {1, 0.25, 1}, {0, 0.25, 1}));
  const GeneratedScene balls = randomSpheres(60, 0.08, seed + 2);
  s.spheres = balls.spheres;
  Sphere big;
  big.center = {0.5, 0.5, 0.5};
  big.radius = 0.3;
  s.spheres.push_back(big);
  return s;
}

// Triangles that stress the comparisons: random ones, ones the ray meets on an edge or a vertex,
// degenerate ones (a segment, a point), and ones with infinite or NaN coordinates.
inline Triangle drawTriangle(Draw& d, const Ray& r, int kind) {
  const Box unit{{-1, -1, -1}, {1, 1, 1}};
  const Vec3 a = d.inBox(unit), b = d.inBox(unit), c = d.inBox(unit);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const Vec3 onRay = r.origin + r.dir * d.range(-0.5, 3);
  switch (kind) {
    case 0:
      return Triangle::fromVertices(a, b, c);
    case 1:
      return Triangle::fromVertices(onRay, b, c);  // the ray through a vertex
    case 2:
      return Triangle::fromVertices(onRay - (b - onRay), b, c);  // through the edge's midpoint
    case 3:
      return Triangle::fromVertices(a, b, b);  // a segment
    case 4:
      return Triangle::fromVertices(a, a, a);  // a point
    case 5:
      return Triangle{a, b - a, {inf, 0, 1}};
    case 6:
      return Triangle{a, {nan, 1, 0}, c - a};
    default:
      return Triangle::fromVertices(a, a + r.dir, c);  // the ray's direction in its plane
  }
}

// A dense mesh, five spheres above it and two planes, as a SceneDesc: for World's queries, planes
// included.
inline SceneDesc meshSpheresAndPlanes() {
  SceneDesc desc;
  const GeneratedScene mesh = denseMesh(16, 0);
  for (const auto& t : mesh.triangles) {
    TriangleDesc td;
    for (int k = 0; k < 3; ++k) td.v[k].position = t.vertex(k);
    desc.triangles.push_back(td);
  }
  for (int i = 0; i < 5; ++i) desc.spheres.push_back(SphereDesc{{i * 0.5 - 1, 1.2, 0}, 0.2, -1, false, {}});
  desc.planes.push_back(PlaneDesc{{0, -1, 0}, {0, 1, 0}, -1});
  desc.planes.push_back(PlaneDesc{{0, 0, -3}, normalize(Vec3{0.1, 0, 1}), -1});
  return desc;
}

struct TestRay {
  Ray ray;
  double tmax;
};

// Render-like and adversarial rays for a grid over `bounds` (the cushioned grid box) with
// resolution cells (nx, ny, nz): from outside towards the scene, from inside, axis-parallel,
// on cell boundaries, from the grid's faces, and with tmax ending inside the grid.
inline std::vector<TestRay> adversarialRays(const Box& bounds, int nx, int ny, int nz, int count, std::uint64_t seed) {
  std::vector<TestRay> rays;
  Draw d(seed);
  const Vec3 size = bounds.size(), c = bounds.center();
  const double radius = length(size) * 2;
  const int n[3] = {nx, ny, nz};
  auto boundary = [&](int a) {
    const int k = int(d.uniform() * (n[a] + 1));
    return bounds.lo[a] + k * (size[a] / n[a]);
  };
  for (int i = 0; i < count; ++i) {
    const int kind = i % 8;
    Ray r;
    double tmax = kInfinity;
    switch (kind) {
      case 0:  // from far outside at the scene
        r.origin = c + d.direction() * radius;
        r.dir = normalize(d.inBox(bounds) - r.origin);
        break;
      case 1:  // from inside, anywhere
        r.origin = d.inBox(bounds);
        r.dir = d.direction();
        break;
      case 2: {  // axis-parallel, with either sign of zero in the other components
        r.origin = d.inBox(bounds);
        const int a = int(d.uniform() * 3);
        Vec3 dir(d.uniform() < 0.5 ? -0.0 : 0.0);
        dir[a] = d.uniform() < 0.5 ? -1 : 1;
        r.dir = dir;
        if (d.uniform() < 0.5) r.origin[a] = d.uniform() < 0.5 ? bounds.lo[a] - size[a] : bounds.hi[a] + size[a];
        break;
      }
      case 3: {  // origin on cell boundary planes, direction in a boundary plane or along one
        r.origin = d.inBox(bounds);
        const int a = int(d.uniform() * 3), b = (a + 1) % 3;
        r.origin[a] = boundary(a);
        r.origin[b] = boundary(b);
        r.dir = d.direction();
        if (d.uniform() < 0.5) r.dir[a] = 0;
        break;
      }
      case 4: {  // from exactly on the grid's boundary, inwards or outwards
        r.origin = d.inBox(bounds);
        const int a = int(d.uniform() * 3);
        r.origin[a] = d.uniform() < 0.5 ? bounds.lo[a] : bounds.hi[a];
        r.dir = d.direction();
        break;
      }
      case 5:  // tmax ending inside the grid
        r.origin = d.inBox(bounds);
        r.dir = d.direction();
        tmax = d.uniform() * length(size) * 0.5;
        break;
      case 6:  // long unnormalized directions from outside
        r.origin = c + d.direction() * radius;
        r.dir = (d.inBox(bounds) - r.origin) * d.range(1e-3, 1e3);
        break;
      default:  // through a cell corner
        r.origin = c + d.direction() * radius;
        {
          Vec3 corner;
          for (int a = 0; a < 3; ++a) corner[a] = boundary(a);
          r.dir = corner - r.origin;
        }
        break;
    }
    rays.push_back({r, tmax});
  }
  return rays;
}

// Every primitive in order, accepting only t < best: the answer World::intersectBruteForce gives.
inline std::optional<Hit> bruteForce(std::span<const Triangle> tris, std::span<const Sphere> spheres, const Ray& r,
                                     double tmax) {
  std::optional<Hit> best;
  double t, u, v;
  for (std::uint32_t i = 0; i < tris.size(); ++i)
    if (intersectTriangle(tris[i], r, 0, tmax, t, u, v)) {
      tmax = t;
      best = Hit{t, {PrimKind::Triangle, i}, u, v};
    }
  for (std::uint32_t i = 0; i < spheres.size(); ++i)
    if (intersectSphere(spheres[i], r, 0, tmax, t)) {
      tmax = t;
      best = Hit{t, {PrimKind::Sphere, i}, 0, 0};
    }
  return best;
}

// Whether a packet's answer for a ray (found, and the hit when found) is the single query's, bit for bit.
inline bool sameHit(const std::optional<Hit>& a, bool found, const Hit& b) {
  if (a.has_value() != found) return false;
  return !a || (a->prim == b.prim && a->t == b.t && a->u == b.u && a->v == b.v);
}

}  // namespace raygrid::testing
