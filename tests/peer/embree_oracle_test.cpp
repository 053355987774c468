// Embree 3 as an oracle for World::intersect/occluded: agreement on at least 99.95 % of rays
// (Embree is float, raygrid double) on generated, default and SPD scenes, and exact agreement
// with brute force on small scenes. Skipped without Embree or without ../shared/scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <fmt/format.h>

#include "../accel/grid/test_scenes.h"
#include "raygrid/accel/world.h"
#include "raygrid/cli/bench_rays.h"
#include "raygrid/cli/bench_trace.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/peer/embree_scene.h"
#include "raygrid/render/camera.h"

namespace raygrid {
namespace {

[[maybe_unused]] constexpr double kMinAgreement = 0.9995;

SceneDesc toDesc(const testing::GeneratedScene& g) {
  SceneDesc desc;
  for (const auto& t : g.triangles) {
    TriangleDesc td;
    for (int k = 0; k < 3; ++k) td.v[k].position = t.vertex(k);
    desc.triangles.push_back(td);
  }
  for (const auto& s : g.spheres) {
    SphereDesc sd;
    sd.center = s.center;
    sd.radius = s.radius;
    sd.ellipsoid = s.ellipsoid;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) sd.linear[r][c] = s.linear[r][c];
    desc.spheres.push_back(sd);
  }
  return desc;
}

// Render-like rays only (from outside at the scene, from inside, ending inside): the
// adversarial kinds built for the grid's cell boundaries probe float against double rounding,
// which is not what this oracle is about.
BenchRaySet randomRays(const World& world, int count, std::uint64_t seed) {
  BenchRaySet set;
  const auto& g = world.grid();
  const auto all = testing::adversarialRays(cushionedBounds(world.bounds()), g.resolution().nx, g.resolution().ny,
                                            g.resolution().nz, count, seed);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const int kind = int(i % 8);
    if (kind != 0 && kind != 1 && kind != 5) continue;
    set.rays.push_back(all[i].ray);
    set.tmax.push_back(all[i].tmax);
  }
  return set;
}

// Without rays whose nearest hit lies within a thousandth of the scene's size of their origin:
// there Embree's float origin alone (a few 1e-8 off) moves t by more than the 1e-4 relative
// tolerance, which says nothing about either traversal.
[[maybe_unused]] BenchRaySet withoutNearStarts(const World& world, const BenchRaySet& in) {
  const double near = 1e-3 * length(world.bounds().size());
  BenchRaySet out;
  out.kind = in.kind;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const auto h = world.intersect(in.rays[i], in.tmax[i]);
    if (h && h->t * length(in.rays[i].dir) < near) continue;
    if (!std::isinf(in.tmax[i]) && std::abs(in.tmax[i] - (h ? h->t : in.tmax[i] * 2)) < 1e-3 * in.tmax[i]) continue;
    out.rays.push_back(in.rays[i]);
    out.tmax.push_back(in.tmax[i]);
  }
  return out;
}

#ifdef RAYGRID_HAVE_EMBREE

// Share of rays on which raygrid and Embree agree, answered through the bench's own loops.
double agreement(const World& world, const EmbreeScene& embree, const BenchRaySet& set, std::size_t* hits = nullptr) {
  BenchResults ours, theirs;
  (void)traceRaygrid(world, set, 1, ours);
  (void)traceEmbree(embree, set, 1, theirs);
  if (hits) {
    *hits = 0;
    for (double t : ours) *hits += std::isfinite(t);
  }
  if (set.size() == 0) return 1;
  return 1.0 - double(countDisagreements(ours, theirs)) / double(set.size());
}

void expectAgreesOnBenchRays(const std::string& name, SceneDesc desc, int size) {
  roundGeometryToFloat(desc);  // as the bench does: both peers see the same float scene
  putWidestCornerFirst(desc);
  const World world = World::build(desc);
  const EmbreeScene embree(world);
  const CameraDesc cam = desc.hasCamera ? desc.camera : frameBox(world.bounds());
  const BenchRays rays = makeBenchRays(world, cam, size, size, 7);
  EXPECT_GT(rays.secondary.size(), std::size_t(size) * size / 20) << name << ": too few primary hits to test";
  for (const BenchRaySet* set : {&rays.primary, &rays.shadow, &rays.secondary})
    EXPECT_GE(agreement(world, embree, *set), kMinAgreement)
        << name << ", " << benchRayKindName(set->kind) << " rays (" << set->size() << ")";
}

TEST(EmbreeOracle, GeneratedScenesAgreeWithEmbree) {
  const testing::GeneratedScene scenes[] = {testing::randomTriangles(2000, 0.04, 11), testing::denseMesh(40, 0),
                                            testing::teapotInStadium(30, 1e4), testing::randomSpheres(500, 0.05, 4)};
  for (const auto& scene : scenes) {
    const World world = World::build(toDesc(scene));
    const EmbreeScene embree(world);
    const BenchRaySet set = withoutNearStarts(world, randomRays(world, 24000, 5));
    std::size_t hits = 0;
    EXPECT_GE(agreement(world, embree, set, &hits), kMinAgreement) << scene.name;
    EXPECT_GT(hits, set.size() / 20) << scene.name << ": too few hits to test";
    BenchRaySet shadow = set;
    shadow.kind = BenchRayKind::Shadow;
    EXPECT_GE(agreement(world, embree, shadow), kMinAgreement) << scene.name << " (occluded)";
  }
}

TEST(EmbreeOracle, EmbreeReportsWorldIndicesAndKinds) {
  // Ellipsoids and planes go to Embree as user geometry; the hit must name the same primitive.
  SceneDesc desc = toDesc(testing::randomSpheres(200, 0.06, 8));
  desc.planes.push_back(PlaneDesc{{0, -0.5, 0}, {0, 1, 0}, -1});
  const World world = World::build(desc);
  const EmbreeScene embree(world);
  EXPECT_GT(embree.layout().ellipsoids, 0u);
  EXPECT_EQ(embree.layout().planes, 1u);
  const BenchRaySet set = randomRays(world, 8000, 6);
  int compared = 0, samePrim = 0;
  for (std::size_t i = 0; i < set.size(); ++i) {
    const auto a = world.intersect(set.rays[i], set.tmax[i]);
    const auto b = embree.intersect(set.rays[i], set.tmax[i]);
    if (!a || !b) continue;
    ++compared;
    samePrim += a->prim == b->prim;
  }
  EXPECT_GT(compared, 500);
  EXPECT_GE(double(samePrim), kMinAgreement * compared);
}

TEST(EmbreePeer, Avx2DeviceIsAnotherKernelSetWhereTheDefaultIsAvx512) {
  const World world = World::build(toDesc(testing::randomTriangles(300, 0.05, 3)));
  const EmbreeScene defaults(world);
  EXPECT_EQ(defaults.isa(), "default");
  if (!defaults.kernels().native16) GTEST_SKIP() << "Embree's default kernels here are " << defaults.kernels().name();
  const EmbreeScene avx2(world, "avx2");
  EXPECT_EQ(avx2.isa(), "avx2");
  EXPECT_TRUE(avx2.kernels().native8);
  EXPECT_FALSE(avx2.kernels().native16) << "isa=avx2 still runs AVX-512 kernels";
}

TEST(EmbreePeer, RebuildTimesTheCommitAndTheMemoryPeakCoversTheScene) {
  SceneDesc desc = toDesc(testing::randomTriangles(3000, 0.04, 12));
  roundGeometryToFloat(desc);
  const World world = World::build(desc);
  EmbreeScene embree(world);
  const std::size_t after = embree.memoryBytes();
  // The float vertex buffer alone is 36 bytes a triangle; the BVH comes on top.
  EXPECT_GT(after, 36u * 3000u);
  EXPECT_GE(embree.peakMemoryBytes(), after);
  const BenchRaySet set = randomRays(world, 4000, 9);
  BenchResults before, again;
  (void)traceEmbree(embree, set, 1, before);
  EXPECT_GT(embree.rebuild(), 0.0);
  EXPECT_GT(embree.commitSeconds(), 0.0);
  // The old scene is released first: memory does not pile up over rebuilds.
  EXPECT_LT(embree.memoryBytes(), after + after / 2);
  EXPECT_LT(embree.peakMemoryBytes(), 2 * after + after / 2);
  (void)traceEmbree(embree, set, 1, again);
  EXPECT_EQ(countDisagreements(before, again, 0), 0u);
}

TEST(EmbreePeer, PacketsOfBothWidthsAnswerAsSingleRays) {
  SceneDesc desc = toDesc(testing::denseMesh(30, 0));
  LightDesc light;
  light.kind = LightKind::Point;
  light.position = {10, 20, 15};
  desc.lights.push_back(light);
  roundGeometryToFloat(desc);
  const World world = World::build(desc);
  const EmbreeScene embree(world);
  const BenchRays rays = makeBenchRays(world, frameBox(world.bounds()), 48, 40, 3);
  ASSERT_GT(rays.shadow.size(), 200u);
  for (const BenchRaySet* set : {&rays.primary, &rays.shadow}) {
    BenchResults single, ours;
    (void)traceEmbree(embree, *set, 1, single);
    (void)traceRaygrid(world, *set, 1, ours);
    for (int lanes : {8, 16}) {
      if (lanes == 16 && !embree.kernels().native16) continue;
      const BenchPackets packets = makeBenchPackets(*set, 48, 40, 4, lanes / 4);
      for (bool coherent : {true, false}) {
        BenchResults theirs;
        (void)traceEmbreePackets(embree, *set, packets, 1, coherent, theirs);
        EXPECT_LE(countDisagreements(single, theirs), set->size() / 2000)
            << benchRayKindName(set->kind) << " " << lanes << (coherent ? " coherent" : " incoherent");
      }
      BenchResults packed;
      (void)traceRaygridPackets(world, *set, packets, 1, packed);
      EXPECT_EQ(countDisagreements(ours, packed, 0), 0u) << benchRayKindName(set->kind) << " raygrid " << lanes;
    }
  }
}

#endif  // RAYGRID_HAVE_EMBREE

TEST(EmbreeOracle, SmallScenesMatchBruteForceExactly) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    testing::GeneratedScene g = testing::randomTriangles(150, 0.1, seed);
    g.spheres = testing::randomSpheres(40, 0.08, seed + 10).spheres;
    SceneDesc desc = toDesc(g);
    desc.planes.push_back(PlaneDesc{{0, -0.1, 0}, normalize(Vec3{0.1, 1, 0.05}), -1});
    const World world = World::build(desc);
    const BenchRaySet set = randomRays(world, 6000, seed);
    int mismatches = 0;
    for (std::size_t i = 0; i < set.size(); ++i) {
      const auto expected = world.intersectBruteForce(set.rays[i], set.tmax[i]);
      const auto got = world.intersect(set.rays[i], set.tmax[i]);
      const bool same = expected.has_value() == got.has_value() &&
                        (!expected || (expected->prim == got->prim && expected->t == got->t && expected->u == got->u &&
                                       expected->v == got->v));
      mismatches += !same;
      mismatches += world.occluded(set.rays[i], set.tmax[i]) != expected.has_value();
    }
    EXPECT_EQ(mismatches, 0) << "seed " << seed;
#ifdef RAYGRID_HAVE_EMBREE
    const EmbreeScene embree(world);
    EXPECT_GE(agreement(world, embree, withoutNearStarts(world, set)), kMinAgreement) << "seed " << seed;
#endif
  }
}

#ifdef RAYGRID_HAVE_EMBREE

TEST(EmbreeOracle, DefaultSceneAgreesWithEmbree) {
  const std::string path = std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent";
  expectAgreesOnBenchRays("default.ray", loadScene(path), 160);
}

TEST(EmbreeOracle, SpdScenesAgreeWithEmbree) {
  const std::string dir = std::string(RAYGRID_SHARED_SCENES) + "/spd";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is absent";
  // rings: 0.5M long thin cylinder facets, where Embree's float normal needs putWidestCornerFirst.
  for (const char* name :
       {"balls_size3.nff", "teapot_size6.nff", "tetra_size6.nff", "mount_size6.nff", "rings_size7.nff"}) {
    const std::string path = dir + "/" + name;
    if (!std::filesystem::exists(path)) continue;
    expectAgreesOnBenchRays(name, loadScene(path), 128);
  }
}

#else

TEST(EmbreeOracle, NeedsEmbree) { GTEST_SKIP() << "built without Embree 3 (RAYGRID_HAVE_EMBREE unset)"; }

#endif  // RAYGRID_HAVE_EMBREE

}  // namespace
}  // namespace raygrid
