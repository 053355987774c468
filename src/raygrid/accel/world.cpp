#include "raygrid/accel/world.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "raygrid/geometry/shape_lanes.h"

namespace raygrid {

namespace {

double maxAbs(const Vec3& v) { return maxComponent(vabs(v)); }

int resolveMaterial(int m, int count) { return (m < 0 || m >= count) ? count : m; }

// A packet's rays (up to 16, `todo` not empty) in lanes: all sixteen, or the first eight when
// todo has no higher bit; lanes outside todo repeat a ray of it.
const RayLanes& packLanes(const Ray* rays, const double* tmax, unsigned todo, RayLanes& lanes) {
  const int first = std::countr_zero(todo), width = todo >> 8 ? RayLanes::kWidth : RayLanes::kWidth / 2;
  for (int k = 0; k < width; ++k) {
    const int j = todo >> k & 1 ? k : first;
    for (int a = 0; a < 3; ++a) {
      lanes.o[a][k] = rays[j].origin[a];
      lanes.d[a][k] = rays[j].dir[a];
    }
    lanes.tmax[k] = tmax[j];
  }
  return lanes;
}

Ray rayOf(const RayLanes& lanes, int k) {
  return Ray{{lanes.o[0][k], lanes.o[1][k], lanes.o[2][k]}, {lanes.d[0][k], lanes.d[1][k], lanes.d[2][k]}};
}

// The rays of `todo` that meet any of the planes on (0, tmax): in lanes where the processor has
// them (the same answers), else ray by ray.
unsigned raysMeetingPlanes(std::span<const Plane> planes, const RayLanes& lanes, unsigned todo) {
  unsigned met = 0;
  if (planes.empty() || todo == 0) return 0;
  if (shapeLanesAvailable()) {
    for (const Plane& p : planes)
      met |= planeHits(p.point.x, p.point.y, p.point.z, p.normal.x, p.normal.y, p.normal.z, lanes, todo & ~met);
    return met;
  }
  double t;
  for (unsigned m = todo; m; m &= m - 1) {
    const int k = std::countr_zero(m);
    const Ray r = rayOf(lanes, k);
    for (const auto& p : planes)
      if (intersectPlane(p, r, 0, lanes.tmax[k], t)) {
        met |= 1u << k;
        break;
      }
  }
  return met;
}

// Primitives per task of the build's parallel loops: large enough that a task's overhead
// (a microsecond or so) is small against its work, small enough to balance two to 64 threads.
constexpr std::size_t kBuildGrain = 8192;

// Up to this many transmissive triangles and spheres are tested one by one for a shadow ray (a
// sphere test costs about a tenth of a grid walk's set-up); more get a grid of their own.
constexpr std::size_t kDirectTransmissive = 8;

// Whether a round sphere's test cannot hit for t > 0: the origin outside and the ray going away.
// Then intersectSphere's roots c/q and q/a are both negative (c > 0, b > 0, so q < 0), so it
// answers false; this says so with two dot products and no division or square root. A shadow ray
// that has crossed a glass sphere asks once more past its far side, outside and going away.
bool sphereBehind(const Sphere& s, const Ray& r) {
  if (s.cone || s.ellipsoid) return false;
  const Vec3 o = r.origin - s.center;
  return dot(o, r.dir) > 0 && dot(o, o) - s.radius * s.radius > 0;
}

// +0 in both coordinates, bit for bit: a triangle whose six are all +0 needs none stored, since
// interpolating zeros gives +0 exactly as stored ones would.
bool isPositiveZero(const Vec2& v) {
  return std::bit_cast<std::uint64_t>(v.x) == 0 && std::bit_cast<std::uint64_t>(v.y) == 0;
}

// What World::surface gives every point of a sphere or cone alike, found once at the build.
SphereShading sphereShading(const Sphere& s) {
  SphereShading sh;
  const Box box = s.bounds();
  sh.offsetScale = maxAbs(s.center) + box.size().x;
  // Latitude runs over half a circumference: 1/(pi r) per unit, r the larger half-extent.
  sh.uvPerUnit = 2 / (3.14159265358979323846 * std::max(maxComponent(box.size()), 1e-300));
  if (s.cone) {
    const Cone c = s.coneSide();
    // The magnitude of its defining data (ray_offset.h): rim centres plus the larger radius.
    sh.offsetScale = std::max(maxAbs(c.base), maxAbs(c.base + c.axis * c.height)) + c.maxRadius();
  }
  return sh;
}

}  // namespace

World World::build(const SceneDesc& desc, const GridSettings& settings) {
  World w;
  w.m_materials = desc.materials;
  const int defaultIndex = int(w.m_materials.size());
  w.m_materials.push_back(defaultMaterial());
  w.m_textures = desc.textures;
  for (const TextureDesc& t : w.m_textures) w.m_mipMaps.emplace_back(t.image);
  w.m_lights = desc.lights;
  w.m_background = desc.background;
  w.m_ambient = desc.ambient;

  // Every element is computed from its own description alone, so the parallel loops give the
  // same arrays as one thread; the box is a min/max reduction, exact in any order.
  const std::size_t nt = desc.triangles.size(), nsph = desc.spheres.size(), ns = nsph + desc.cones.size();
  w.m_triangles.resize(nt);
  w.m_triangleShading.resize(nt);
  w.m_triangleNormals.resize(nt);  // written only where a triangle has normals: untouched pages cost nothing
  w.m_triangleUvs.resize(nt);
  w.m_spheres.resize(ns);
  w.m_sphereMaterial.resize(ns);
  w.m_sphereShading.resize(ns);
  struct Found {
    Box bounds;
    bool normals = false, uvs = false;
  };
  const auto join = [](Found a, const Found& b) {
    a.bounds.extend(b.bounds);
    a.normals |= b.normals;
    a.uvs |= b.uvs;
    return a;
  };
  const Found tris = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, nt, kBuildGrain), Found{},
      [&](const tbb::blocked_range<std::size_t>& range, Found found) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          const TriangleDesc& td = desc.triangles[i];
          const Triangle tri = Triangle::fromVertices(td.v[0].position, td.v[1].position, td.v[2].position);
          TriangleShading& sh = w.m_triangleShading[i];
          sh.hasUv = td.hasUv;
          sh.material = resolveMaterial(td.material, defaultIndex);
          sh.offsetScale = std::max({maxAbs(td.v[0].position), maxAbs(td.v[1].position), maxAbs(td.v[2].position)});
          sh.normals = lengthSquared(td.v[0].normal) > 0 || lengthSquared(td.v[1].normal) > 0 ||
                       lengthSquared(td.v[2].normal) > 0;
          if (sh.normals) {
            const Vec3 face = tri.faceNormal();
            for (int k = 0; k < 3; ++k) {
              const Vec3 n = td.v[k].normal;
              w.m_triangleNormals[i][k] = lengthSquared(n) > 0 ? normalize(n) : face;
            }
          }
          sh.uvs = !isPositiveZero(td.v[0].uv) || !isPositiveZero(td.v[1].uv) || !isPositiveZero(td.v[2].uv);
          if (sh.uvs)
            for (int k = 0; k < 3; ++k) w.m_triangleUvs[i][k] = td.v[k].uv;
          w.m_triangles[i] = tri;
          found.bounds.extend(tri.bounds());
          found.normals |= sh.normals;
          found.uvs |= sh.uvs;
        }
        return found;
      },
      join);
  if (!tris.normals) w.m_triangleNormals = decltype(w.m_triangleNormals)();  // frees the untouched block
  if (!tris.uvs) w.m_triangleUvs = decltype(w.m_triangleUvs)();

  const Box sphereBounds = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, ns, kBuildGrain), Box{},
      [&](const tbb::blocked_range<std::size_t>& range, Box box) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          if (i >= nsph) {
            // Cones follow the spheres in the same array (sphere.h): the grid bins them alike.
            const ConeDesc& cd = desc.cones[i - nsph];
            Sphere s;
            s.setCone(Cone::fromEnds(cd.base, cd.baseRadius, cd.apex, cd.apexRadius));
            w.m_spheres[i] = s;
            w.m_sphereMaterial[i] = resolveMaterial(cd.material, defaultIndex);
            w.m_sphereShading[i] = sphereShading(s);
            box.extend(s.bounds());
            continue;
          }
          const SphereDesc& sd = desc.spheres[i];
          Sphere s;
          s.center = sd.center;
          s.radius = sd.radius;
          s.ellipsoid = sd.ellipsoid;
          if (sd.ellipsoid) {
            // Inverse of the 3x3 linear part by cofactors; readers have rejected singular matrices.
            const auto& a = sd.linear;
            const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                               a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                               a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
            const double id = 1.0 / det;
            for (int r = 0; r < 3; ++r)
              for (int c = 0; c < 3; ++c) s.linear[r][c] = a[r][c];
            s.inv[0][0] = (a[1][1] * a[2][2] - a[1][2] * a[2][1]) * id;
            s.inv[0][1] = (a[0][2] * a[2][1] - a[0][1] * a[2][2]) * id;
            s.inv[0][2] = (a[0][1] * a[1][2] - a[0][2] * a[1][1]) * id;
            s.inv[1][0] = (a[1][2] * a[2][0] - a[1][0] * a[2][2]) * id;
            s.inv[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) * id;
            s.inv[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) * id;
            s.inv[2][0] = (a[1][0] * a[2][1] - a[1][1] * a[2][0]) * id;
            s.inv[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) * id;
            s.inv[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) * id;
          }
          w.m_spheres[i] = s;
          w.m_sphereMaterial[i] = resolveMaterial(sd.material, defaultIndex);
          w.m_sphereShading[i] = sphereShading(s);
          box.extend(s.bounds());
        }
        return box;
      },
      [](Box a, const Box& b) {
        a.extend(b);
        return a;
      });
  w.m_bounds = tris.bounds;
  w.m_bounds.extend(sphereBounds);

  for (const auto& pd : desc.planes) {
    w.m_planes.push_back(Plane{pd.point, normalize(pd.normal)});
    w.m_planeMaterial.push_back(resolveMaterial(pd.material, defaultIndex));
    w.m_planeFrames.push_back(w.m_planes.back().frame());
  }
  for (const auto& m : w.m_materials) w.m_anyTransmissive |= m.hasTransmission();
  w.m_grid.build(w.m_triangles, w.m_spheres, settings);
  w.buildShadowGrids(settings);
  return w;
}

void World::buildShadowGrids(const GridSettings& settings) {
  const auto transmits = [&](int material) { return m_materials[std::size_t(material)].hasTransmission(); };
  for (std::uint32_t i = 0; i < m_planes.size(); ++i) {
    if (!transmits(m_planeMaterial[i])) {
      m_opaquePlanes.push_back(m_planes[i]);
      continue;
    }
    m_transmissivePlanes.push_back(m_planes[i]);
    m_transmissivePlaneIndex.push_back(i);
  }
  if (!m_anyTransmissive) return;
  for (std::uint32_t i = 0; i < m_triangles.size(); ++i) {
    if (!transmits(m_triangleShading[i].material)) continue;
    m_transmissiveTriangles.push_back(m_triangles[i]);
    m_transmissiveTriangleIndex.push_back(i);
  }
  for (std::uint32_t i = 0; i < m_spheres.size(); ++i) {
    if (!transmits(m_sphereMaterial[i])) continue;
    m_transmissiveSpheres.push_back(m_spheres[i]);
    m_transmissiveSphereIndex.push_back(i);
  }
  const std::size_t transmissive = m_transmissiveTriangles.size() + m_transmissiveSpheres.size();
  m_opaqueIsWhole = transmissive == 0;
  if (!m_opaqueIsWhole) {
    m_opaqueTriangles.reserve(m_triangles.size() - m_transmissiveTriangles.size());
    for (std::size_t i = 0; i < m_triangles.size(); ++i)
      if (!transmits(m_triangleShading[i].material)) m_opaqueTriangles.push_back(m_triangles[i]);
    m_opaqueSpheres.reserve(m_spheres.size() - m_transmissiveSpheres.size());
    for (std::size_t i = 0; i < m_spheres.size(); ++i)
      if (!transmits(m_sphereMaterial[i])) m_opaqueSpheres.push_back(m_spheres[i]);
    // The scene's settings: the opaque primitives are most of it, as a rule.
    m_opaqueGrid.build(m_opaqueTriangles, m_opaqueSpheres, settings);
  }
  if (transmissive <= kDirectTransmissive) {
    bool round = m_transmissiveTriangles.empty() && m_transmissivePlanes.empty();
    for (const Sphere& s : m_transmissiveSpheres) round &= !s.cone && !s.ellipsoid;
    for (std::size_t i = 0; round && i < m_transmissiveSpheres.size(); ++i) {
      const std::uint32_t k = m_transmissiveSphereIndex[i];
      m_roundGlass.push_back(
          {m_spheres[k].center, m_spheres[k].radius, m_sphereShading[k].offsetScale, m_sphereMaterial[k]});
    }
    return;
  }
  // Its own automatic resolution: a fixed one asked for the whole scene means nothing here.
  GridSettings own;
  own.memoryLimitBytes = settings.memoryLimitBytes;
  m_transmissiveGrid.build(m_transmissiveTriangles, m_transmissiveSpheres, own);
  m_transmissiveGridBuilt = true;
}

void World::rebuildGrid(const GridSettings& settings) {
  // Both may throw; the old grids stay valid then.
  Grid g, opaque;
  g.build(m_triangles, m_spheres, settings);
  if (!m_opaqueIsWhole) opaque.build(m_opaqueTriangles, m_opaqueSpheres, settings);
  m_grid = std::move(g);
  if (!m_opaqueIsWhole) m_opaqueGrid = std::move(opaque);
}

std::optional<Hit> World::intersect(const Ray& r, double tmax, TraversalStats* stats) const {
  if (stats) ++stats->rays;
  std::optional<Hit> best = m_grid.intersect(r, tmax, stats);
  if (best) tmax = best->t;
  double t;
  for (std::uint32_t i = 0; i < m_planes.size(); ++i)
    if (intersectPlane(m_planes[i], r, 0, tmax, t)) {
      tmax = t;
      best = Hit{t, {PrimKind::Plane, i}, 0, 0};
    }
  if (stats) stats->primTests += m_planes.size();
  return best;
}

bool World::occluded(const Ray& r, double tmax, TraversalStats* stats) const {
  if (stats) ++stats->rays;
  double t;
  for (const auto& p : m_planes)
    if (intersectPlane(p, r, 0, tmax, t)) return true;
  return m_grid.occluded(r, tmax, stats);
}

bool World::occludedOpaque(const Ray& r, double tmax, TraversalStats* stats) const {
  if (stats) ++stats->rays;
  double t;
  for (const auto& p : m_opaquePlanes)
    if (intersectPlane(p, r, 0, tmax, t)) return true;
  return opaqueGrid().occluded(r, tmax, stats);
}

ShadowOcclusion World::shadowOcclusion(const Ray& r, double tmax, TraversalStats* stats) const {
  // Opaque first: most shadow rays that meet anything meet an opaque surface, and one ends the
  // answer whatever transmits in front of it.
  if (occludedOpaque(r, tmax, stats)) return ShadowOcclusion::Opaque;
  return crossesTransmissive(r, tmax, stats) ? ShadowOcclusion::Transmissive : ShadowOcclusion::Clear;
}

unsigned World::occludedOpaqueLanes(const RayLanes& rays, unsigned valid, TraversalStats* stats) const {
  valid &= (1u << Grid::kWidePacketSize) - 1;
  if (stats) stats->rays += unsigned(std::popcount(valid));
  const unsigned byPlane = raysMeetingPlanes(m_opaquePlanes, rays, valid);
  return byPlane | opaqueGrid().occludedLanes(rays, valid & ~byPlane, stats);
}

void World::shadowOcclusionLanes(const RayLanes& rays, unsigned valid, ShadowOcclusion* out,
                                 TraversalStats* stats) const {
  valid &= (1u << Grid::kWidePacketSize) - 1;
  const unsigned blocked = occludedOpaqueLanes(rays, valid, stats);
  const unsigned crossing = crossesTransmissive(rays, valid & ~blocked, stats);
  for (unsigned m = valid; m; m &= m - 1) {
    const int k = std::countr_zero(m);
    out[k] = blocked >> k & 1    ? ShadowOcclusion::Opaque
             : crossing >> k & 1 ? ShadowOcclusion::Transmissive
                                 : ShadowOcclusion::Clear;
  }
}

unsigned World::crossesTransmissive(const RayLanes& rays, unsigned todo, TraversalStats* stats) const {
  if (!m_anyTransmissive || todo == 0) return 0;
  unsigned crossing = 0;
  if (m_transmissiveGridBuilt) {
    for (unsigned m = todo; m; m &= m - 1) {
      const int k = std::countr_zero(m);
      if (crossesTransmissive(rayOf(rays, k), rays.tmax[k], stats)) crossing |= 1u << k;
    }
    return crossing;
  }
  // The single ray's tests, primitive by primitive across the rays still open; an answer is
  // "any", so the order changes nothing. Planes and round spheres go in lanes where the processor
  // has them (the same answers, shape_lanes.h).
  double t, u, v;
  crossing = raysMeetingPlanes(m_transmissivePlanes, rays, todo);
  unsigned open = todo & ~crossing;
  if (stats) stats->primTests += (m_transmissiveTriangles.size() + m_transmissiveSpheres.size()) * std::popcount(open);
  const bool lanes = shapeLanesAvailable();
  for (const Sphere& s : m_transmissiveSpheres) {
    if (open == 0) return crossing;
    if (lanes && !s.cone && !s.ellipsoid) {
      crossing |= roundSphereHits(s.center.x, s.center.y, s.center.z, s.radius, rays, open);
    } else {
      for (unsigned m = open; m; m &= m - 1) {
        const int k = std::countr_zero(m);
        if (intersectSphere(s, rayOf(rays, k), 0, rays.tmax[k], t)) crossing |= 1u << k;
      }
    }
    open &= ~crossing;
  }
  for (unsigned m = open; m; m &= m - 1) {
    const int k = std::countr_zero(m);
    const Ray r = rayOf(rays, k);
    for (const Triangle& tri : m_transmissiveTriangles)
      if (intersectTriangle(tri, r, 0, rays.tmax[k], t, u, v)) {
        crossing |= 1u << k;
        break;
      }
  }
  return crossing;
}

void World::shadowOcclusion8(const Ray* rays, const double* tmax, unsigned valid, ShadowOcclusion* out,
                             TraversalStats* stats) const {
  shadowOcclusion16(rays, tmax, valid & 0xffu, out, stats);
}

void World::shadowOcclusion16(const Ray* rays, const double* tmax, unsigned valid, ShadowOcclusion* out,
                              TraversalStats* stats) const {
  valid &= (1u << Grid::kWidePacketSize) - 1;
  if (valid == 0) return;
  RayLanes lanes;
  shadowOcclusionLanes(packLanes(rays, tmax, valid, lanes), valid, out, stats);
}

bool World::crossesTransmissive(const Ray& r, double tmax, TraversalStats* stats) const {
  if (!m_anyTransmissive) return false;
  double t;
  for (const auto& p : m_transmissivePlanes)
    if (intersectPlane(p, r, 0, tmax, t)) return true;
  if (m_transmissiveGridBuilt) return m_transmissiveGrid.occluded(r, tmax, stats);
  // A few glass objects: testing them costs less than setting up a grid walk.
  if (stats) stats->primTests += m_transmissiveTriangles.size() + m_transmissiveSpheres.size();
  double u, v;
  for (const Sphere& s : m_transmissiveSpheres)
    if (intersectSphere(s, r, 0, tmax, t)) return true;
  for (const Triangle& tri : m_transmissiveTriangles)
    if (intersectTriangle(tri, r, 0, tmax, t, u, v)) return true;
  return false;
}

std::optional<Hit> World::intersectTransmissive(const Ray& r, double tmax, TraversalStats* stats) const {
  if (stats) ++stats->rays;
  // The order and the strict limits of intersect (the grid's contract, then the planes), so that
  // ties between equal t go to the same primitive.
  std::optional<Hit> best;
  double t, u, v;
  if (m_transmissiveGridBuilt) {
    best = m_transmissiveGrid.intersect(r, tmax, stats);
    if (best) {
      const bool sphere = best->prim.kind == PrimKind::Sphere;
      best->prim.index = (sphere ? m_transmissiveSphereIndex : m_transmissiveTriangleIndex)[best->prim.index];
      tmax = best->t;
    }
  } else {
    if (stats) stats->primTests += m_transmissiveTriangles.size() + m_transmissiveSpheres.size();
    for (std::size_t i = 0; i < m_transmissiveTriangles.size(); ++i)
      if (intersectTriangle(m_transmissiveTriangles[i], r, 0, tmax, t, u, v)) {
        tmax = t;
        best = Hit{t, {PrimKind::Triangle, m_transmissiveTriangleIndex[i]}, u, v};
      }
    for (std::size_t i = 0; i < m_transmissiveSpheres.size(); ++i)
      if (!sphereBehind(m_transmissiveSpheres[i], r) && intersectSphere(m_transmissiveSpheres[i], r, 0, tmax, t)) {
        tmax = t;
        best = Hit{t, {PrimKind::Sphere, m_transmissiveSphereIndex[i]}, 0, 0};
      }
  }
  for (std::size_t i = 0; i < m_transmissivePlanes.size(); ++i)
    if (intersectPlane(m_transmissivePlanes[i], r, 0, tmax, t)) {
      tmax = t;
      best = Hit{t, {PrimKind::Plane, m_transmissivePlaneIndex[i]}, 0, 0};
    }
  if (stats) stats->primTests += m_transmissivePlanes.size();
  return best;
}

namespace {

// A packet of `width` rays through the grid's query `grid`, then the planes, as intersect8 and
// intersect16 answer it.
template <class GridQuery>
unsigned packetWithPlanes(std::span<const Plane> planes, int width, const Ray* rays, const double* tmax, unsigned valid,
                          Hit* hits, TraversalStats* stats, GridQuery&& grid) {
  valid &= (1u << width) - 1;
  if (stats) stats->rays += unsigned(std::popcount(valid));
  unsigned found = grid(valid);
  if (planes.empty()) return found;
  for (unsigned m = valid; m; m &= m - 1) {
    const int k = std::countr_zero(m);
    double limit = found >> k & 1 ? hits[k].t : tmax[k], t;
    for (std::uint32_t i = 0; i < planes.size(); ++i)
      if (intersectPlane(planes[i], rays[k], 0, limit, t)) {
        limit = t;
        hits[k] = Hit{t, {PrimKind::Plane, i}, 0, 0};
        found |= 1u << k;
      }
  }
  if (stats) stats->primTests += planes.size() * unsigned(std::popcount(valid));
  return found;
}

}  // namespace

unsigned World::intersect8(const Ray* rays, const double* tmax, unsigned valid, Hit* hits,
                           TraversalStats* stats) const {
  return packetWithPlanes(m_planes, Grid::kPacketSize, rays, tmax, valid, hits, stats,
                          [&](unsigned v) { return m_grid.intersect8(rays, tmax, v, hits, stats); });
}

unsigned World::occluded8(const Ray* rays, const double* tmax, unsigned valid, TraversalStats* stats) const {
  return occluded16(rays, tmax, valid & 0xffu, stats);
}

unsigned World::intersect16(const Ray* rays, const double* tmax, unsigned valid, Hit* hits,
                            TraversalStats* stats) const {
  return packetWithPlanes(m_planes, Grid::kWidePacketSize, rays, tmax, valid, hits, stats,
                          [&](unsigned v) { return m_grid.intersect16(rays, tmax, v, hits, stats); });
}

unsigned World::occluded16(const Ray* rays, const double* tmax, unsigned valid, TraversalStats* stats) const {
  valid &= (1u << Grid::kWidePacketSize) - 1;
  if (valid == 0) {
    return 0;
  }
  RayLanes lanes;
  return occludedLanes(packLanes(rays, tmax, valid, lanes), valid, stats);
}

unsigned World::occludedLanes(const RayLanes& rays, unsigned valid, TraversalStats* stats) const {
  valid &= (1u << Grid::kWidePacketSize) - 1;
  if (stats) stats->rays += unsigned(std::popcount(valid));
  const unsigned byPlane = raysMeetingPlanes(m_planes, rays, valid);
  return byPlane | m_grid.occludedLanes(rays, valid & ~byPlane, stats);
}

std::optional<Hit> World::intersectBruteForce(const Ray& r, double tmax) const {
  std::optional<Hit> best;
  double t, u, v;
  for (std::uint32_t i = 0; i < m_triangles.size(); ++i)
    if (intersectTriangle(m_triangles[i], r, 0, tmax, t, u, v)) {
      tmax = t;
      best = Hit{t, {PrimKind::Triangle, i}, u, v};
    }
  for (std::uint32_t i = 0; i < m_spheres.size(); ++i)
    if (intersectSphere(m_spheres[i], r, 0, tmax, t)) {
      tmax = t;
      best = Hit{t, {PrimKind::Sphere, i}, 0, 0};
    }
  for (std::uint32_t i = 0; i < m_planes.size(); ++i)
    if (intersectPlane(m_planes[i], r, 0, tmax, t)) {
      tmax = t;
      best = Hit{t, {PrimKind::Plane, i}, 0, 0};
    }
  return best;
}

bool World::textured(int material) const {
  const int t = m_materials[std::size_t(material)].texture;
  return t >= 0 && t < int(m_textures.size());
}

SurfacePoint World::surface(const Ray& r, const Hit& h, SurfaceUv uvs) const {
  SurfacePoint sp;
  switch (h.prim.kind) {
    case PrimKind::Triangle: {
      const Triangle& tri = m_triangles[h.prim.index];
      const TriangleShading& sh = m_triangleShading[h.prim.index];
      const double w = 1 - h.u - h.v;
      sp.p = tri.p0 + tri.e1 * h.u + tri.e2 * h.v;
      sp.ng = tri.faceNormal();
      // Without stored normals every vertex has the face normal, interpolated all the same so
      // that the result is what it was when the face normal was stored three times.
      const std::array<Vec3, 3> face{sp.ng, sp.ng, sp.ng};
      const std::array<Vec3, 3>& n = sh.normals ? m_triangleNormals[h.prim.index] : face;
      sp.ns = normalize(n[0] * w + n[1] * h.u + n[2] * h.v);
      if (lengthSquared(sp.ns) == 0 || !isFinite(sp.ns)) sp.ns = sp.ng;
      static constexpr std::array<Vec2, 3> kNoUv{};
      const std::array<Vec2, 3>& uv = sh.uvs ? m_triangleUvs[h.prim.index] : kNoUv;
      sp.uv = uv[0] * w + uv[1] * h.u + uv[2] * h.v;
      sp.hasUv = sh.hasUv;
      sp.material = sh.material;
      sp.offsetScale = sh.offsetScale;
      // Only a texture lookup reads it (two square roots): left 0 where there is none.
      if (uvs == SurfaceUv::WhenTexturedUnfiltered || (uvs == SurfaceUv::WhenTextured && !textured(sp.material))) break;
      // The square root of the triangle's area in texture space over its area in world space.
      const Vec2 a{uv[1].x - uv[0].x, uv[1].y - uv[0].y}, b{uv[2].x - uv[0].x, uv[2].y - uv[0].y};
      const double worldArea = length(cross(tri.e1, tri.e2));
      sp.uvPerUnit = worldArea > 0 ? std::sqrt(std::abs(a.x * b.y - a.y * b.x) / worldArea) : 0;
      break;
    }
    case PrimKind::Sphere: {
      const Sphere& s = m_spheres[h.prim.index];
      sp.p = s.project(r.at(h.t));
      sp.ng = s.normalAt(sp.p);
      sp.ns = sp.ng;
      sp.material = m_sphereMaterial[h.prim.index];
      sp.hasUv = uvs == SurfaceUv::Always || textured(sp.material);  // WhenTextured* alike
      sp.offsetScale = m_sphereShading[h.prim.index].offsetScale;
      sp.uvPerUnit = m_sphereShading[h.prim.index].uvPerUnit;
      if (s.cone) {
        if (!sp.hasUv) break;
        const Cone c = s.coneSide();
        // (angle around the axis, height along it), both in [0, 1].
        const Vec3 q = sp.p - c.base;
        const double z = dot(q, c.axis);
        const Vec3 u = normalize(cross(c.axis, std::abs(c.axis.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
        const Vec3 v = cross(c.axis, u);
        sp.uv = {0.5 + std::atan2(dot(q, v), dot(q, u)) / (2 * 3.14159265358979323846), z / c.height};
        break;
      }
      if (!sp.hasUv) break;
      // Spherical (longitude, latitude) coordinates around the local y axis.
      const Vec3 local = s.ellipsoid ? Sphere::apply(s.inv, sp.p - s.center) : sp.p - s.center;
      const Vec3 d = normalize(local);
      sp.uv = {0.5 + std::atan2(d.x, d.z) / (2 * 3.14159265358979323846),
               0.5 + std::asin(std::clamp(d.y, -1.0, 1.0)) / 3.14159265358979323846};
      break;
    }
    case PrimKind::Plane: {
      const Plane& pl = m_planes[h.prim.index];
      const Vec3 q = r.at(h.t);
      sp.p = q - pl.normal * dot(q - pl.point, pl.normal);
      sp.ng = pl.normal;
      sp.ns = pl.normal;
      sp.material = m_planeMaterial[h.prim.index];
      sp.hasUv = uvs == SurfaceUv::Always || textured(sp.material);  // WhenTextured* alike
      sp.uvPerUnit = 1;
      if (sp.hasUv) {
        const Frame& f = m_planeFrames[h.prim.index];
        const Vec3 rel = sp.p - pl.point;
        sp.uv = {dot(rel, f.s), dot(rel, f.t)};
      }
      sp.offsetScale = maxAbs(pl.point);
      break;
    }
  }
  if (dot(sp.ns, sp.ng) < 0) sp.ns = -sp.ns;
  return sp;
}

std::size_t World::opaqueGridBytes() const {
  if (m_opaqueIsWhole) return 0;
  return m_opaqueGrid.memoryBytes() + m_opaqueTriangles.capacity() * sizeof(Triangle) +
         m_opaqueSpheres.capacity() * sizeof(Sphere);
}

std::size_t World::shadowGridsBytes() const {
  std::size_t bytes = opaqueGridBytes() + m_transmissiveTriangles.capacity() * sizeof(Triangle) +
                      m_transmissiveSpheres.capacity() * sizeof(Sphere) +
                      (m_transmissiveTriangleIndex.capacity() + m_transmissiveSphereIndex.capacity() +
                       m_transmissivePlaneIndex.capacity()) *
                          sizeof(std::uint32_t);
  if (m_transmissiveGridBuilt) bytes += m_transmissiveGrid.memoryBytes();
  return bytes;
}

std::size_t World::geometryBytes() const {
  return m_triangles.size() * (sizeof(Triangle) + sizeof(TriangleShading)) +
         m_triangleNormals.size() * sizeof(m_triangleNormals[0]) + m_triangleUvs.size() * sizeof(m_triangleUvs[0]) +
         m_spheres.size() * (sizeof(Sphere) + sizeof(int) + sizeof(SphereShading)) +
         m_planes.size() * (sizeof(Plane) + sizeof(int) + sizeof(Frame));
}

}  // namespace raygrid
