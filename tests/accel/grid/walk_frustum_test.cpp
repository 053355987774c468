// The frustum kernel's packets of 8 and 16 rays (Grid::intersect8/16, occluded8/16) against the
// same rays one by one, bit for bit: camera blocks, converging shadow rays, rays along cell faces
// and edges, rays through triangles' vertices and edges, staggered starts, packets whose rays
// cross into other octants (the fallback) and partial masks, on generated scenes (flat, nested,
// split everywhere, outliers, spheres, walls in cell faces after empty space) and SPD scenes;
// then the lanes kernel, still selectable.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "raygrid/accel/grid/grid.h"
#include "raygrid/accel/world.h"
#include "raygrid/geometry/ray_offset.h"
#include "raygrid/geometry/shape_lanes.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/render/camera.h"
#include "test_scenes.h"

namespace raygrid {
namespace {

using testing::Draw;
using testing::GeneratedScene;
using testing::sameHit;

struct Packet {
  std::vector<Ray> rays;
  std::vector<double> tmax;
};

// Packets of `width` rays in the shapes renderers make, and worse. Boundaries of the top level's
// cells (n of them per axis over `bounds`) are where rounding could lose a hit.
std::vector<Packet> hostilePackets(const GeneratedScene& scene, const Box& bounds, const int n[3], int width, int count,
                                   std::uint64_t seed) {
  Draw d(seed);
  const Vec3 size = bounds.size(), c = bounds.center();
  const double radius = length(size) * 2, extent = length(size);
  auto boundary = [&](int a) { return bounds.lo[a] + int(d.uniform() * (n[a] + 1)) * (size[a] / n[a]); };
  std::vector<Packet> packets;
  for (int i = 0; i < count; ++i) {
    const int kind = i % 9;
    const double spread = extent * (d.uniform() < 0.5 ? 1e-3 : 3e-2);
    const Vec3 eye = c + d.direction() * radius, target = d.inBox(bounds), light = c + d.direction() * radius;
    const Vec3 patch = d.inBox(bounds);
    const int axis = int(d.uniform() * 3), side = (axis + 1) % 3;
    const double face = boundary(side), edge = boundary((axis + 2) % 3);
    const Vec3 toward = normalize(target - eye);
    Packet p;
    for (int k = 0; k < width; ++k) {
      const double fx = (k % 4) * spread, fy = (k / 4) * spread;
      Ray r;
      double tmax = kInfinity;
      switch (kind) {
        case 0:  // a camera's 4×2 or 4×4 block of pixels
          r = {eye, normalize(target + Vec3{fx, fy, fx - fy} - eye)};
          break;
        case 1:  // shadow rays from a patch of surface, converging on a light
          r = {patch + Vec3{fx, fy, fx * fy}, light - (patch + Vec3{fx, fy, fx * fy})};
          tmax = 1;
          break;
        case 2: {  // in the plane of a cell face (no component across it), some on a cell edge too
          r = {patch + Vec3{fx, fy, fx + fy}, toward};
          r.origin[side] = face;
          r.dir[side] = k % 2 ? 0.0 : -0.0;
          if (k % 3 == 0) {
            r.origin[(axis + 2) % 3] = edge;
            r.dir[(axis + 2) % 3] = 0;
          }
          break;
        }
        case 3: {  // through triangles' vertices and the middles of their edges
          const Triangle& t = scene.triangles[std::size_t(d.uniform() * double(scene.triangles.size()))];
          const Vec3 at = k % 3 == 0 ? t.vertex(k % 3) : (t.vertex(k % 3) + t.vertex((k + 1) % 3)) * 0.5;
          r = {eye + Vec3{fx, fy, 0}, at - (eye + Vec3{fx, fy, 0})};
          break;
        }
        case 4:  // from far outside along a cell face, axis-parallel
          r.origin = patch + Vec3{fx, fy, fx};
          r.origin[side] = face;
          r.origin[axis] = bounds.lo[axis] - size[axis];
          r.dir = Vec3(0.0);
          r.dir[axis] = 1;
          break;
        case 5:  // staggered: one direction, origins cells apart along it, tmax cut short
          r = {patch + toward * (k * extent * 0.02), toward};
          tmax = k % 2 ? kInfinity : d.uniform() * extent * 0.5;
          break;
        case 6:  // coherent but for one ray crossing into another octant: the fallback
          r = {eye, normalize(target + Vec3{fx, fy, 0} - eye)};
          if (k == width - 1) r.dir = -r.dir;
          break;
        case 7:  // a camera's, unnormalized, of different lengths
          r = {eye, (target + Vec3{fx, fy, fx} - eye) * d.range(1e-3, 1e3)};
          break;
        default:  // diverging from one point into every octant
          r = {patch, d.direction()};
          break;
      }
      p.rays.push_back(r);
      p.tmax.push_back(tmax);
    }
    packets.push_back(std::move(p));
  }
  return packets;
}

unsigned intersectN(const Grid& g, int width, const Ray* r, const double* tmax, unsigned valid, Hit* hits,
                    TraversalStats* stats) {
  return width == 8 ? g.intersect8(r, tmax, valid, hits, stats) : g.intersect16(r, tmax, valid, hits, stats);
}
unsigned occludedN(const Grid& g, int width, const Ray* r, const double* tmax, unsigned valid, TraversalStats* stats) {
  return width == 8 ? g.occluded8(r, tmax, valid, stats) : g.occluded16(r, tmax, valid, stats);
}

// Every packet against its rays one by one, full mask, a random part of it and (16 rays) its
// upper half alone; the any-hit answers also from the rays given in lanes (Grid::occludedLanes),
// NaNs in the others. Returns how many were walked together (their counters differ from their
// rays' own).
int expectAsSingleRays(const Grid& grid, const std::vector<Packet>& packets, int width, const std::string& what) {
  Draw d(3);
  int together = 0, hits = 0;
  const unsigned full = (1u << width) - 1;
  for (std::size_t i = 0; i < packets.size(); ++i) {
    const Packet& p = packets[i];
    for (const unsigned valid : {full, unsigned(d.uniform() * double(full + 1)), full & 0xff00u}) {
      Hit got[16];
      TraversalStats packet, single;
      const unsigned found = intersectN(grid, width, p.rays.data(), p.tmax.data(), valid, got, &packet);
      const unsigned occluded = occludedN(grid, width, p.rays.data(), p.tmax.data(), valid, nullptr);
      RayLanes lanes;
      for (int k = 0; k < RayLanes::kWidth; ++k) {
        const bool in = k < width && (valid >> k & 1);
        for (int a = 0; a < 3; ++a) {
          lanes.o[a][k] = in ? p.rays[std::size_t(k)].origin[a] : std::nan("");
          lanes.d[a][k] = in ? p.rays[std::size_t(k)].dir[a] : std::nan("");
        }
        lanes.tmax[k] = in ? p.tmax[std::size_t(k)] : std::nan("");
      }
      const unsigned occludedInLanes = grid.occludedLanes(lanes, valid, nullptr);
      EXPECT_EQ(occludedInLanes & ~valid, 0u) << what << ": an invalid lane answered";
      for (int k = 0; k < width; ++k) {
        if (!(valid >> k & 1)) {
          EXPECT_FALSE((found | occluded) >> k & 1) << what << ": an invalid lane answered";
          continue;
        }
        EXPECT_EQ((occludedInLanes >> k & 1) != 0, (occluded >> k & 1) != 0)
            << what << ": packet " << i << " ray " << k << " mask " << valid << " in lanes";
        const auto expected = grid.intersect(p.rays[std::size_t(k)], p.tmax[std::size_t(k)], &single);
        hits += expected.has_value();
        const bool same = sameHit(expected, found >> k & 1, got[k]);
        const bool sameOcclusion =
            grid.occluded(p.rays[std::size_t(k)], p.tmax[std::size_t(k)], nullptr) == ((occluded >> k & 1) != 0);
        EXPECT_TRUE(same) << what << ": packet " << i << " (kind " << i % 9 << ") ray " << k << " mask " << valid;
        EXPECT_TRUE(sameOcclusion) << what << ": packet " << i << " (kind " << i % 9 << ") ray " << k;
        if (!same || !sameOcclusion) return together;
      }
      together += packet.cellsVisited != single.cellsVisited;
    }
  }
  EXPECT_GT(hits, 0) << what;
  return together;
}

void expectSceneAsSingleRays(const GeneratedScene& scene, int packets) {
  for (const GridResolution& res : {GridResolution{}, GridResolution{7, 3, 11}, GridResolution{32, 32, 32}})
    for (const double nested : {kNestedLambda, 0.0, 8.0}) {
      GridSettings settings{res};
      settings.nestedLambda = nested;
      if (nested == 8.0) settings.nestThreshold = 0;  // every occupied cell split, finely
      Grid grid;
      grid.build(scene.triangles, scene.spheres, settings);
      const GridResolution r = grid.resolution();
      const int n[3] = {r.nx, r.ny, r.nz};
      for (const int width : {8, 16}) {
        const std::string what = scene.name + " at " + r.str() + ", nested λ " + std::to_string(nested) + ", " +
                                 std::to_string(width) + " rays";
        const int together =
            expectAsSingleRays(grid, hostilePackets(scene, grid.bounds(), n, width, packets, 7), width, what);
        EXPECT_GT(together, packets / 10) << what << ": the packets were hardly ever walked together";
      }
    }
}

TEST(GridFrustum, RandomTrianglesAnswerAsSingleRays) {
  expectSceneAsSingleRays(testing::randomTriangles(3000, 0.03, 3), 270);
}
TEST(GridFrustum, DenseMeshAnswersAsSingleRays) { expectSceneAsSingleRays(testing::denseMesh(40, 0), 270); }
TEST(GridFrustum, TeapotInStadiumAnswersAsSingleRays) {
  expectSceneAsSingleRays(testing::teapotInStadium(30, 100), 270);
}
TEST(GridFrustum, SpheresAnswerAsSingleRays) {
  GeneratedScene scene = testing::randomSpheres(800, 0.05, 4);
  const GeneratedScene mesh = testing::denseMesh(12, 0);
  scene.triangles = mesh.triangles;  // the vertex-aimed packets need triangles
  expectSceneAsSingleRays(scene, 270);
}
TEST(GridFrustum, AwkwardMixAnswersAsSingleRays) { expectSceneAsSingleRays(testing::awkwardMix(6), 270); }

// Walls in the planes of top-level cell faces or just past them, across empty cells: the packets
// leap through the empty space and land on a face, from where the walk goes on without searching
// for each ray's slice; hits on the walls, on their edges and beside them must be those of single
// rays.
TEST(GridFrustum, LeapsOntoWallsInCellFacesAnswerAsSingleRays) {
  GeneratedScene scene;
  scene.name = "walls in cell faces";
  const double size = 16;
  auto corner = [&](const Vec3& at) {
    scene.triangles.push_back(Triangle::fromVertices(at, at + Vec3{0.2, 0, 0}, at + Vec3{0, 0.2, 0}));
  };
  corner(Vec3{0, 0, 0});
  corner(Vec3{size - 0.2, size - 0.2, size});
  GridSettings settings{GridResolution{16, 16, 16}};
  Grid probe;
  probe.build(scene.triangles, scene.spheres, settings);
  const Box box = probe.bounds();
  const double cell = (box.hi.x - box.lo.x) / 16;
  std::vector<double> faces;
  for (const int j : {5, 8, 11, 14}) {
    // On the face, or a third of a cell past it: then in the slice beyond the face alone, the
    // one a ray leaping up to the face goes on from.
    const double x = box.lo.x + j * cell + (j % 2 ? cell / 3 : 0);
    faces.push_back(x);
    const double lo = 2 + j * 0.3, hi = 13 - j * 0.2;
    scene.triangles.push_back(Triangle::fromVertices(Vec3{x, lo, lo}, Vec3{x, hi, lo}, Vec3{x, lo, hi}));
  }
  Grid grid;
  grid.build(scene.triangles, scene.spheres, settings);
  ASSERT_EQ(grid.bounds().lo.x, box.lo.x);
  Draw d(11);
  for (const int width : {8, 16}) {
    std::vector<Packet> packets;
    for (int i = 0; i < 240; ++i) {
      const Vec3 eye{-30 + d.uniform() * 20, d.range(-10, 26), d.range(-10, 26)};
      // Aimed at a wall's inside, one of its edges or its corner, a block of rays around it.
      const double x = faces[std::size_t(i) % faces.size()];
      const int j = i % 3;
      Vec3 at{x, d.range(2, 12), d.range(2, 12)};
      if (j == 1) at.z = at.y;                            // near the hypotenuse's line
      if (j == 2) at = Vec3{x, 2 + (i % 4) * 0.3, at.z};  // near the edge along z
      const double spread = i % 2 ? 1e-3 : 0.2;
      Packet p;
      for (int k = 0; k < width; ++k) {
        const Vec3 target = at + Vec3{0, (k % 4 - 1.5) * spread, (k / 4 - 1.5) * spread};
        p.rays.push_back(Ray{eye, target - eye});
        p.tmax.push_back(i % 5 == 0 ? 1.0 : kInfinity);  // some end on the wall
      }
      packets.push_back(std::move(p));
    }
    const int together = expectAsSingleRays(grid, packets, width, scene.name + ", " + std::to_string(width) + " rays");
    EXPECT_GT(together, 100) << width << " rays: the packets were hardly ever walked together";
  }
}

// Leaves of many triangles met by one to three rays of a packet, which tests them ray by ray, four
// triangles at a time (nearest hits accepted lane by lane, any hit ending a ray): a cluster of small triangles in one
// top cell (a few crossing into the next cells, through the mailbox) with a sphere among them, unsplit, nested and
// split everywhere. One, two or three rays of each packet aim at a triangle's inside, edge or vertex, just beside a
// vertex, or at the sphere; the others pass far from the cluster, start past it, or end short of it.
TEST(GridFrustum, CrowdedLeavesMetByFewRaysAnswerAsSingleRays) {
  GeneratedScene scene;
  scene.name = "crowded leaves";
  Draw d(17);
  const Vec3 centre{6, 6, 6};
  for (int i = 0; i < 23; ++i) {
    const Vec3 a = centre + Vec3{d.range(-1.5, 1.5), d.range(-1.5, 1.5), d.range(-1.5, 1.5)};
    const double size = i % 3 == 0 ? 3.0 : 0.6;
    scene.triangles.push_back(
        Triangle::fromVertices(a, a + Vec3{d.range(-1, 1), 1, 0} * size, a + Vec3{0, d.range(-1, 1), 1} * size));
  }
  scene.spheres.push_back(Sphere{centre + Vec3{0.5, 0.2, -0.3}, 0.3});
  scene.triangles.push_back(Triangle::fromVertices(Vec3{0, 0, 0}, Vec3{0.2, 0, 0}, Vec3{0, 0.2, 0}));
  scene.triangles.push_back(Triangle::fromVertices(Vec3{16, 16, 16}, Vec3{15.8, 16, 16}, Vec3{16, 15.8, 16}));
  const std::size_t clustered = scene.triangles.size() - 2;
  for (const double nested : {0.0, kNestedLambda, 8.0}) {
    GridSettings settings{GridResolution{4, 4, 4}};
    settings.nestedLambda = nested;
    if (nested == 8.0) settings.nestThreshold = 0;
    Grid grid;
    grid.build(scene.triangles, scene.spheres, settings);
    for (const int width : {8, 16}) {
      std::vector<Packet> packets;
      for (int i = 0; i < 400; ++i) {
        const Vec3 dir{d.range(1, 2), d.range(0.05, 0.6), d.range(0.05, 0.6)};
        // The rays at the cluster: lanes i, i + 5 and i + 9 (mod width), one to three of them.
        const unsigned chosen =
            1u << (i % width) | (i % 3 > 0 ? 1u << ((i + 5) % width) : 0u) | (i % 3 > 1 ? 1u << ((i + 9) % width) : 0u);
        Packet p;
        for (int k = 0; k < width; ++k) {
          if (chosen >> k & 1) {
            const int j = i + 7 * k;
            // The same triangle for each of them, each ray its own point on it and its own end.
            const Triangle& t = scene.triangles[std::size_t(i) % clustered];
            const double u = d.uniform(), v = d.uniform() * (1 - u);
            Vec3 target = t.p0 + t.e1 * u + t.e2 * v;                   // inside
            if (j % 5 == 1) target = t.p0 + t.e1 * u + t.e2 * (1 - u);  // on the far edge
            if (j % 5 == 2) target = t.p0 + t.e1;                       // on a vertex
            if (j % 5 == 3) target = t.p0 - (t.e1 + t.e2) * 1e-9;       // just beside one
            if (j % 5 == 4) target = scene.spheres[0].center;
            p.rays.push_back(Ray{target - dir * 2, dir});
            p.tmax.push_back(j % 7 == 0 ? 1.5 : j % 7 == 1 ? 2.0 : 4.0);  // short of it, at it, past it
          } else if (k % 3 == 0) {
            p.rays.push_back(Ray{Vec3{1 + 0.1 * k, 13, 1 + 0.3 * k}, dir});  // far from the cluster
            p.tmax.push_back(kInfinity);
          } else if (k % 3 == 1) {
            p.rays.push_back(Ray{centre + Vec3{2.5, 0.1 * k, -0.1 * k}, dir});  // starting past it
            p.tmax.push_back(kInfinity);
          } else {
            p.rays.push_back(Ray{centre - dir * 2 + Vec3{0, 0.01 * k, 0}, dir});  // ending short of it
            p.tmax.push_back(0.5);
          }
        }
        packets.push_back(std::move(p));
      }
      const std::string what =
          scene.name + ", nested λ " + std::to_string(nested) + ", " + std::to_string(width) + " rays";
      EXPECT_GT(expectAsSingleRays(grid, packets, width, what), 200) << what << ": hardly ever walked together";
    }
  }
}

// The lanes kernel (the one processors without AVX-512 run), chosen at the first packet query of
// the process; each test runs in a process of its own under ctest.
TEST(GridFrustum, LanesKernelStillAnswersAsSingleRays) {
  ::setenv("RAYGRID_PACKETS", "lanes", 1);
  expectSceneAsSingleRays(testing::denseMesh(30, 0), 135);
  ::unsetenv("RAYGRID_PACKETS");
}

// Hostile packets of `width` rays over a World's grid (its triangles, its cell boundaries).
std::vector<Packet> worldPackets(const World& world, int width, int count, std::uint64_t seed) {
  const GridResolution r = world.grid().resolution();
  const int n[3] = {r.nx, r.ny, r.nz};
  GeneratedScene scene;
  scene.triangles.assign(world.triangles().begin(), world.triangles().end());
  return hostilePackets(scene, world.grid().bounds(), n, width, count, seed);
}

TEST(GridFrustum, WorldWithPlanesAnswersAsSingleRays) {
  const SceneDesc desc = testing::meshSpheresAndPlanes();
  const World world = World::build(desc);
  int planeHits = 0;
  for (const int width : {8, 16})
    for (const Packet& p : worldPackets(world, width, 180, 21)) {
      const unsigned valid = width == 8 ? 0xb7u : 0xd7b5u;
      Hit got[16];
      const unsigned found = width == 8 ? world.intersect8(p.rays.data(), p.tmax.data(), valid, got)
                                        : world.intersect16(p.rays.data(), p.tmax.data(), valid, got);
      const unsigned occluded = width == 8 ? world.occluded8(p.rays.data(), p.tmax.data(), valid)
                                           : world.occluded16(p.rays.data(), p.tmax.data(), valid);
      for (int k = 0; k < width; ++k) {
        if (!(valid >> k & 1)) continue;
        const auto expected = world.intersect(p.rays[std::size_t(k)], p.tmax[std::size_t(k)]);
        planeHits += expected && expected->prim.kind == PrimKind::Plane;
        ASSERT_TRUE(sameHit(expected, found >> k & 1, got[k])) << width << " rays, ray " << k;
        ASSERT_EQ(world.occluded(p.rays[std::size_t(k)], p.tmax[std::size_t(k)]), (occluded >> k & 1) != 0);
      }
    }
  EXPECT_GT(planeHits, 0) << "some rays must end on a plane";
}

// World packs a shadow packet's rays into lanes once and hands them to the grid; rays in `valid`
// that the grid leaves out (not finite, tmax not above 0) keep their own values in those lanes
// (the grid overwrites them with a ray it walks). Each answer is still the single ray's.
TEST(GridFrustum, WorldPacketsWithRaysLeftOutAnswerAsSingleRays) {
  const SceneDesc desc = testing::meshSpheresAndPlanes();
  const World world = World::build(desc);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int leftOut = 0;
  for (const int width : {8, 16})
    for (Packet p : worldPackets(world, width, 120, 33)) {
      // Lanes 1 and width - 2 are left out: one not finite, one with no length to walk.
      p.rays[1].dir.y = nan;
      p.tmax[std::size_t(width - 2)] = 0;
      leftOut += 2;
      const unsigned valid = (1u << width) - 1;
      const unsigned occluded = width == 8 ? world.occluded8(p.rays.data(), p.tmax.data(), valid)
                                           : world.occluded16(p.rays.data(), p.tmax.data(), valid);
      ShadowOcclusion answers[16];
      if (width == 8)
        world.shadowOcclusion8(p.rays.data(), p.tmax.data(), valid, answers);
      else
        world.shadowOcclusion16(p.rays.data(), p.tmax.data(), valid, answers);
      for (int k = 0; k < width; ++k) {
        const Ray& ray = p.rays[std::size_t(k)];
        const double tmax = p.tmax[std::size_t(k)];
        ASSERT_EQ(world.occluded(ray, tmax), (occluded >> k & 1) != 0) << width << " rays, ray " << k;
        ASSERT_EQ(world.shadowOcclusion(ray, tmax), answers[k]) << width << " rays, ray " << k;
      }
    }
  EXPECT_GT(leftOut, 0);
}

// SPD scenes as packet_bench traces them: 4×2 and 4×4 blocks of camera rays, and the shadow rays
// from their hits to the first light.
void expectSpdBlocksAsSingleRays(const char* file, int size) {
  const std::filesystem::path path = std::filesystem::path(RAYGRID_SHARED_SCENES) / "spd" / file;
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  const SceneDesc desc = loadScene(path.string());
  const World world = World::build(desc);
  const Camera cam(desc.hasCamera ? desc.camera : frameBox(world.bounds()), size, size);
  const Vec3 light = desc.lights.empty() ? cam.desc().eye : desc.lights[0].position;
  std::size_t mismatches = 0, hits = 0, shadowed = 0;
  for (const int bh : {2, 4}) {
    const int width = 4 * bh;
    for (int by = 0; by < size; by += bh)
      for (int bx = 0; bx < size; bx += 4) {
        Ray eye[16], shadow[16];
        double eyeTmax[16], shadowTmax[16];
        unsigned valid = 0, shadowValid = 0;
        for (int k = 0; k < width; ++k) {
          eye[k] = cam.pixelCentreRay(std::min(bx + k % 4, size - 1), std::min(by + k / 4, size - 1));
          eyeTmax[k] = kInfinity;
          shadow[k] = eye[k];
          shadowTmax[k] = 1;
          valid |= unsigned(bx + k % 4 < size && by + k / 4 < size) << k;
          const auto h = valid >> k & 1 ? world.intersect(eye[k], kInfinity) : std::nullopt;
          if (!h) continue;
          const SurfacePoint sp = world.surface(eye[k], *h);
          const Vec3 ng = dot(sp.ng, eye[k].dir) > 0 ? -sp.ng : sp.ng;
          const Vec3 o = offsetRayOrigin(sp.p, ng, light - sp.p, sp.offsetScale);
          shadow[k] = {o, light - o};
          shadowValid |= 1u << k;
        }
        Hit got[16];
        const unsigned found =
            width == 8 ? world.intersect8(eye, eyeTmax, valid, got) : world.intersect16(eye, eyeTmax, valid, got);
        const unsigned occluded = width == 8 ? world.occluded8(shadow, shadowTmax, shadowValid)
                                             : world.occluded16(shadow, shadowTmax, shadowValid);
        for (int k = 0; k < width; ++k) {
          if (valid >> k & 1) {
            const auto expected = world.intersect(eye[k], kInfinity);
            hits += expected.has_value();
            mismatches += !sameHit(expected, found >> k & 1, got[k]);
          }
          if (shadowValid >> k & 1) {
            const bool expected = world.occluded(shadow[k], 1);
            shadowed += expected;
            mismatches += expected != ((occluded >> k & 1) != 0);
          }
        }
      }
  }
  EXPECT_EQ(mismatches, 0u) << file;
  EXPECT_GT(hits, std::size_t(size * size) / 10) << file;
  EXPECT_GT(shadowed, 0u) << file;
}

TEST(GridFrustumSpd, TetraBlocksAnswerAsSingleRays) { expectSpdBlocksAsSingleRays("tetra_size6.nff", 128); }
TEST(GridFrustumSpd, TeapotBlocksAnswerAsSingleRays) { expectSpdBlocksAsSingleRays("teapot_size6.nff", 128); }
TEST(GridFrustumSpd, MountainBlocksAnswerAsSingleRays) { expectSpdBlocksAsSingleRays("mount_size6.nff", 96); }
TEST(GridFrustumSpd, BallsBlocksAnswerAsSingleRays) { expectSpdBlocksAsSingleRays("balls_size3.nff", 96); }
TEST(GridFrustumSpd, TreeBlocksAnswerAsSingleRays) { expectSpdBlocksAsSingleRays("tree_size11.nff", 64); }
TEST(GridFrustumSpd, RingsBlocksAnswerAsSingleRays) { expectSpdBlocksAsSingleRays("rings_size7.nff", 48); }

}  // namespace
}  // namespace raygrid
