// Packets of eight rays against the same rays one by one, bit for bit: the lane kernels against
// the scalar triangle test, then Grid::intersect8 / occluded8 and World's on generated scenes
// (nested and flat grids, outliers, spheres through the mailbox, planes), on coherent packets
// (a camera's, shadow rays to a light, axis-parallel rays with either zero), random ones (mixed
// octants: the fallback), partial masks and short tmax, and on SPD scenes when they are present.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "raygrid/accel/grid/grid.h"
#include "raygrid/accel/world.h"
#include "raygrid/geometry/triangle_pair.h"
#include "raygrid/geometry/triangle_quad.h"
#include "raygrid/geometry/triangle_rays.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/render/camera.h"
#include "test_scenes.h"

namespace raygrid {
namespace {

using testing::Draw;
using testing::sameHit;
using testing::TestRay;
constexpr int kN = Grid::kPacketSize;

RayLanes8 lanesOf(const Ray (&r)[kN]) {
  RayLanes8 l;
  for (int k = 0; k < kN; ++k)
    for (int a = 0; a < 3; ++a) {
      l.o[a][k] = r[k].origin[a];
      l.d[a][k] = r[k].dir[a];
    }
  return l;
}

// One triangle against eight rays in the lanes (both kernels), against the scalar test per ray.
TEST(GridPacketLanes, RaysInLanesAnswerBitForBitAsTheScalarTest) {
  Draw d(77);
  int hits = 0, checked = 0;
  for (int i = 0; i < 20000; ++i) {
    Ray r[kN];
    double tmax[kN];
    // Half the packets coherent (the rays near the first), half random.
    const bool coherent = i % 2 == 0;
    for (int k = 0; k < kN; ++k) {
      r[k] = {d.inBox(Box{{-2, -2, -2}, {2, 2, 2}}), d.direction() * d.range(0.1, 10)};
      if (coherent && k > 0) r[k] = {r[0].origin + d.direction() * 0.05, r[0].dir + d.direction() * 0.05};
      tmax[k] = d.uniform() < 0.2 ? kInfinity : d.range(0.05, 3);
    }
    // Drawn against one of the rays (through its vertex, edge, in its plane...), so that the
    // awkward cases meet at least one lane.
    const Triangle tri = testing::drawTriangle(d, r[int(d.uniform() * kN)], int(d.uniform() * 8));
    const RayLanes8 lanes = lanesOf(r);
    const unsigned groupsSse2 = unsigned(d.uniform() * 16), groupsAvx = unsigned(d.uniform() * 4);
    double t[kN], u[kN], v[kN], ta[kN], ua[kN], va[kN];
    const int sse2 = intersectTriangleRaysSse2(tri, lanes, groupsSse2, tmax, t, u, v);
    const int avx = cpuHasAvx() ? intersectTriangleRaysAvx(&tri.p0.x, lanes, groupsAvx, tmax, ta, ua, va) : 0;
    for (int k = 0; k < kN; ++k) {
      double st = 0, su = 0, sv = 0;
      const bool hit = intersectTriangle(tri, r[k], 0, tmax[k], st, su, sv);
      ++checked;
      hits += hit;
      const bool inSse2 = groupsSse2 >> (k / 2) & 1, inAvx = groupsAvx >> (k / 4) & 1;
      ASSERT_EQ(hit && inSse2, (sse2 >> k & 1) != 0) << "ray " << i << " lane " << k;
      if (hit && inSse2) {
        EXPECT_TRUE(st == t[k] && su == u[k] && sv == v[k]) << "ray " << i << " lane " << k;
      }
      if (!cpuHasAvx()) continue;
      ASSERT_EQ(hit && inAvx, (avx >> k & 1) != 0) << "ray " << i << " lane " << k;
      if (hit && inAvx) {
        EXPECT_TRUE(st == ta[k] && su == ua[k] && sv == va[k]) << "ray " << i << " lane " << k;
      }
    }
  }
  EXPECT_GT(hits, checked / 50) << "the set must exercise hits, not only misses";
}

// Packets of eight rays in the shapes renderers make, and worse, over the box of a grid.
std::vector<TestRay> packetRays(const Box& bounds, int packets, std::uint64_t seed) {
  Draw d(seed);
  const Vec3 size = bounds.size(), c = bounds.center();
  const double radius = length(size) * 2, extent = length(size);
  std::vector<TestRay> rays;
  for (int i = 0; i < packets; ++i) {
    const int kind = i % 7;
    // The packet's spread: from a fraction of a cell to a few cells of a coarse grid.
    const double spread = extent * (d.uniform() < 0.5 ? 1e-3 : 2e-2);
    const Vec3 eye = c + d.direction() * radius, target = d.inBox(bounds), light = c + d.direction() * radius;
    const Vec3 patch = d.inBox(bounds);
    const int axis = int(d.uniform() * 3);
    const double sign = d.uniform() < 0.5 ? -1 : 1;
    for (int k = 0; k < kN; ++k) {
      const Vec3 jitter = d.direction() * spread * d.uniform();
      Ray r;
      double tmax = kInfinity;
      switch (kind) {
        case 0:  // a camera's neighbouring pixels
          r = {eye, normalize(target + jitter - eye)};
          break;
        case 1:  // shadow rays from a patch of surface to a light, tmax at the light
          r = {patch + jitter, light - (patch + jitter)};
          tmax = 1;
          break;
        case 2: {  // axis-parallel, with either zero in the other components, from a patch or outside
          r.origin = patch + Vec3{k * spread, (k % 3) * spread, (k % 2) * spread};
          Vec3 dir(d.uniform() < 0.5 ? -0.0 : 0.0);
          dir[axis] = sign;
          r.dir = dir;
          if (k % 2) r.origin[axis] = sign > 0 ? bounds.lo[axis] - size[axis] : bounds.hi[axis] + size[axis];
          break;
        }
        case 3:  // starting inside the grid, coherent, with tmax cut short
          r = {patch + jitter, normalize(target - patch) + jitter / extent};
          tmax = d.uniform() < 0.5 ? kInfinity : d.uniform() * extent * 0.5;
          break;
        case 4:  // a camera's, unnormalized and of different lengths
          r = {eye, (target + jitter - eye) * d.range(1e-3, 1e3)};
          break;
        case 5:  // zero components on one axis only, the others coherent
          r = {patch + jitter, normalize(target - patch)};
          r.dir[axis] = k % 2 ? 0.0 : -0.0;
          break;
        default:  // random: mixed octants, the packet goes ray by ray
          r = {d.inBox(bounds), d.direction()};
          tmax = d.uniform() < 0.3 ? d.uniform() * extent : kInfinity;
          break;
      }
      rays.push_back({r, tmax});
    }
  }
  return rays;
}

void packetAt(const std::vector<TestRay>& rays, std::size_t i, Ray (&r)[kN], double (&tmax)[kN]) {
  for (int k = 0; k < kN; ++k) {
    r[k] = rays[i + std::size_t(k)].ray;
    tmax[k] = rays[i + std::size_t(k)].tmax;
  }
}

// Every packet against its rays one by one, with the full mask and with a random part of it;
// returns how many packets' counters differ from their rays' (walked together, not ray by ray).
int expectPacketsAsSingleRays(const Grid& grid, const std::vector<TestRay>& rays, std::uint64_t seed,
                              const std::string& what) {
  Draw d(seed);
  int together = 0, hits = 0;
  for (std::size_t i = 0; i + kN <= rays.size(); i += kN) {
    Ray r[kN];
    double tmax[kN];
    packetAt(rays, i, r, tmax);
    for (const unsigned valid : {0xffu, unsigned(d.uniform() * 256)}) {
      Hit got[kN];
      TraversalStats packet, single;
      const unsigned found = grid.intersect8(r, tmax, valid, got, &packet);
      const unsigned occluded = grid.occluded8(r, tmax, valid, nullptr);
      for (int k = 0; k < kN; ++k) {
        if (!(valid >> k & 1)) {
          EXPECT_FALSE((found | occluded) >> k & 1) << what << ": an invalid lane answered";
          continue;
        }
        const auto expected = grid.intersect(r[k], tmax[k], &single);
        hits += expected.has_value();
        const bool same = sameHit(expected, found >> k & 1, got[k]);
        const bool sameOcclusion = grid.occluded(r[k], tmax[k], nullptr) == ((occluded >> k & 1) != 0);
        EXPECT_TRUE(same) << what << ": packet " << i / kN << " ray " << k << " mask " << valid;
        EXPECT_TRUE(sameOcclusion) << what << ": packet " << i / kN << " ray " << k << " mask " << valid;
        if (!same || !sameOcclusion) return together;
      }
      together += packet.cellsVisited != single.cellsVisited;
    }
  }
  EXPECT_GT(hits, 0) << what;
  return together;
}

const GridResolution kResolutions[] = {GridResolution{}, GridResolution{7, 3, 11}, GridResolution{1, 1, 1},
                                       GridResolution{64, 64, 64}};

void expectSceneAsSingleRays(const testing::GeneratedScene& scene, int packets) {
  for (const GridResolution& res : kResolutions)
    for (const double nested : {kNestedLambda, 0.0, 8.0}) {
      GridSettings settings{res};
      settings.nestedLambda = nested;
      if (nested == 8.0) settings.nestThreshold = 0;  // every occupied cell split, finely
      Grid grid;
      grid.build(scene.triangles, scene.spheres, settings);
      const std::string what = scene.name + " at " + grid.resolution().str() + ", nested λ " + std::to_string(nested);
      const int together = expectPacketsAsSingleRays(grid, packetRays(grid.bounds(), packets, 5), 11, what);
      EXPECT_GT(together, packets / 10) << what << ": the packets were hardly ever walked together";
    }
}

TEST(GridPacket, RandomTrianglesAnswerAsSingleRays) {
  expectSceneAsSingleRays(testing::randomTriangles(3000, 0.03, 3), 300);
}
TEST(GridPacket, DenseMeshAnswersAsSingleRays) { expectSceneAsSingleRays(testing::denseMesh(40, 0), 300); }
TEST(GridPacket, TeapotInStadiumAnswersAsSingleRays) {
  const testing::GeneratedScene scene = testing::teapotInStadium(30, 100);
  Grid grid;
  grid.build(scene.triangles, scene.spheres, {});
  ASSERT_FALSE(grid.outliers().empty()) << "the floor should be an outlier";
  expectSceneAsSingleRays(scene, 300);
}
TEST(GridPacket, SpheresAndEllipsoidsAnswerAsSingleRays) {
  expectSceneAsSingleRays(testing::randomSpheres(800, 0.05, 4), 300);
}
TEST(GridPacket, AwkwardMixAnswersAsSingleRays) { expectSceneAsSingleRays(testing::awkwardMix(6), 300); }

// The baseline kernel (two rays per SSE2 register), chosen at the first packet query of the
// process; each test runs in a process of its own under ctest.
TEST(GridPacket, Sse2LanesAnswerAsSingleRays) {
  ::setenv("RAYGRID_SIMD", "sse2", 1);
  expectSceneAsSingleRays(testing::denseMesh(30, 0), 200);
  ::unsetenv("RAYGRID_SIMD");
}

TEST(GridPacket, AdversarialRaysAnswerAsSingleRays) {
  const testing::GeneratedScene scene = testing::awkwardMix(9);
  for (const GridResolution& res : kResolutions) {
    Grid grid;
    grid.build(scene.triangles, scene.spheres, GridSettings{res});
    const GridResolution n = grid.resolution();
    expectPacketsAsSingleRays(grid, testing::adversarialRays(grid.bounds(), n.nx, n.ny, n.nz, 4000, 13), 17,
                              "adversarial at " + n.str());
  }
}

TEST(GridPacket, EmptyGridAndInvalidRaysAnswerAsSingleRays) {
  Grid empty;
  empty.build({}, {}, {});
  Ray r[kN];
  double tmax[kN];
  for (int k = 0; k < kN; ++k) {
    r[k] = {{0, 0, -5}, {0.01 * k, 0, 1}};
    tmax[k] = k == 3 ? 0 : (k == 4 ? -1 : kInfinity);
  }
  r[5].dir.x = std::numeric_limits<double>::quiet_NaN();
  r[6].origin.y = kInfinity;
  Hit hits[kN];
  EXPECT_EQ(empty.intersect8(r, tmax, 0xff, hits, nullptr), 0u);
  EXPECT_EQ(empty.occluded8(r, tmax, 0xff, nullptr), 0u);
  const testing::GeneratedScene scene = testing::denseMesh(20, 0);
  Grid grid;
  grid.build(scene.triangles, scene.spheres, {});
  const unsigned found = grid.intersect8(r, tmax, 0xff, hits, nullptr);
  const unsigned occluded = grid.occluded8(r, tmax, 0xff, nullptr);
  for (int k = 0; k < kN; ++k) {
    EXPECT_TRUE(sameHit(grid.intersect(r[k], tmax[k], nullptr), found >> k & 1, hits[k])) << k;
    EXPECT_EQ(grid.occluded(r[k], tmax[k], nullptr), (occluded >> k & 1) != 0) << k;
  }
  EXPECT_EQ(found & 0x78u, 0u) << "zero or negative tmax and non-finite rays hit nothing";
}

TEST(GridPacket, WorldWithPlanesAnswersAsSingleRays) {
  const SceneDesc desc = testing::meshSpheresAndPlanes();
  const World world = World::build(desc);
  const std::vector<TestRay> rays = packetRays(world.grid().bounds(), 400, 21);
  int hits = 0;
  for (std::size_t i = 0; i + kN <= rays.size(); i += kN) {
    Ray r[kN];
    double tmax[kN];
    packetAt(rays, i, r, tmax);
    const unsigned valid = i % 3 ? 0xffu : 0x5au;
    Hit got[kN];
    const unsigned found = world.intersect8(r, tmax, valid, got);
    const unsigned occluded = world.occluded8(r, tmax, valid);
    for (int k = 0; k < kN; ++k) {
      if (!(valid >> k & 1)) continue;
      const auto expected = world.intersect(r[k], tmax[k]);
      hits += expected && expected->prim.kind == PrimKind::Plane;
      ASSERT_TRUE(sameHit(expected, found >> k & 1, got[k])) << "packet " << i / kN << " ray " << k;
      ASSERT_EQ(world.occluded(r[k], tmax[k]), (occluded >> k & 1) != 0) << "packet " << i / kN << " ray " << k;
    }
  }
  EXPECT_GT(hits, 0) << "some rays must end on a plane";
}

// SPD scenes as the bench traces them: eight consecutive pixels' primary rays, and the shadow
// rays of consecutive hits to the first light.
void expectSpdSceneAsSingleRays(const char* file, int size) {
  const std::filesystem::path path = std::filesystem::path(RAYGRID_SHARED_SCENES) / "spd" / file;
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  const SceneDesc desc = loadScene(path.string());
  const World world = World::build(desc);
  const Camera cam(desc.hasCamera ? desc.camera : frameBox(world.bounds()), size, size);
  std::vector<Ray> primary, shadow;
  std::vector<double> shadowTmax;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const Ray eye = cam.pixelCentreRay(x, y);
      primary.push_back(eye);
      const auto hit = world.intersect(eye, kInfinity);
      if (!hit || desc.lights.empty()) continue;
      const Vec3 p = eye.at(hit->t * (1 - 1e-9));
      shadow.push_back({p, desc.lights[0].position - p});
      shadowTmax.push_back(1);
    }
  const std::vector<double> primaryTmax(primary.size(), kInfinity);
  std::size_t mismatches = 0, hits = 0;
  Hit got[kN];
  for (std::size_t i = 0; i < primary.size(); i += kN) {
    const unsigned valid = (1u << std::min<std::size_t>(kN, primary.size() - i)) - 1;
    const unsigned found = world.intersect8(&primary[i], &primaryTmax[i], valid, got);
    for (int k = 0; valid >> k & 1; ++k) {
      const auto expected = world.intersect(primary[i + std::size_t(k)], kInfinity);
      hits += expected.has_value();
      mismatches += !sameHit(expected, found >> k & 1, got[k]);
    }
  }
  for (std::size_t i = 0; i < shadow.size(); i += kN) {
    const unsigned valid = (1u << std::min<std::size_t>(kN, shadow.size() - i)) - 1;
    const unsigned occluded = world.occluded8(&shadow[i], &shadowTmax[i], valid);
    for (int k = 0; valid >> k & 1; ++k)
      mismatches += world.occluded(shadow[i + std::size_t(k)], 1) != ((occluded >> k & 1) != 0);
  }
  EXPECT_EQ(mismatches, 0u) << file;
  EXPECT_GT(hits, primary.size() / 10) << file;
}

TEST(GridPacketSpd, TetraAnswersAsSingleRays) { expectSpdSceneAsSingleRays("tetra_size6.nff", 128); }
TEST(GridPacketSpd, TeapotAnswersAsSingleRays) { expectSpdSceneAsSingleRays("teapot_size6.nff", 128); }
TEST(GridPacketSpd, MountainAnswersAsSingleRays) { expectSpdSceneAsSingleRays("mount_size6.nff", 96); }
TEST(GridPacketSpd, BallsAnswerAsSingleRays) { expectSpdSceneAsSingleRays("balls_size3.nff", 96); }
TEST(GridPacketSpd, GearsAnswerAsSingleRays) { expectSpdSceneAsSingleRays("gears_size4.nff.xz", 64); }

}  // namespace
}  // namespace raygrid
