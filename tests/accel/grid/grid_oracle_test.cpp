// The grid against brute force: identical hits (t, primitive, u, v) on generated scenes at
// several resolutions, with adversarial rays; occluded agrees; concurrent queries agree.
#include <gtest/gtest.h>

#include <thread>

#include <fmt/format.h>

#include "raygrid/accel/grid/grid.h"
#include "raygrid/accel/world.h"
#include "test_scenes.h"

namespace raygrid {
namespace {

using testing::adversarialRays;
using testing::bruteForce;
using testing::GeneratedScene;

std::string describe(const Ray& r, double tmax) {
  return fmt::format("ray o=({:a},{:a},{:a}) d=({:a},{:a},{:a}) tmax={}", r.origin.x, r.origin.y, r.origin.z, r.dir.x,
                     r.dir.y, r.dir.z, tmax);
}

// The nested level three ways: none (a flat grid), the default, and one that splits every
// occupied top cell finely, so that each scene is walked through one and two levels.
struct Nesting {
  const char* name;
  double lambda;
  std::size_t threshold;
};
constexpr Nesting kNestings[] = {{"flat", 0, 0}, {"nested", kNestedLambda, kNestThreshold}, {"fine", 8, 0}};

// Returns the number of rays that hit, so a test can insist that it exercised something.
int expectMatchesBruteForce(const GeneratedScene& scene, GridResolution res, int rayCount, std::uint64_t seed,
                            const Nesting& nesting) {
  GridSettings settings{res};
  settings.nestedLambda = nesting.lambda;
  settings.nestThreshold = nesting.threshold;
  Grid grid;
  grid.build(scene.triangles, scene.spheres, settings);
  const GridResolution r = grid.resolution();
  int hits = 0, mismatches = 0;
  // Rays aimed at the grid's cells, and rays over the whole scene (outliers lie outside the grid).
  auto rays = adversarialRays(grid.bounds(), r.nx, r.ny, r.nz, rayCount, seed);
  for (const auto& extra : adversarialRays(cushionedBounds(scene.bounds()), 5, 5, 5, rayCount / 4, seed + 100))
    rays.push_back(extra);
  for (const auto& [ray, tmax] : rays) {
    const auto expected = bruteForce(scene.triangles, scene.spheres, ray, tmax);
    TraversalStats stats;
    const auto got = grid.intersect(ray, tmax, &stats);
    const bool occ = grid.occluded(ray, tmax, nullptr);
    hits += expected.has_value();
    bool ok = expected.has_value() == got.has_value() && occ == expected.has_value();
    if (ok && expected)
      ok = expected->prim == got->prim && expected->t == got->t && expected->u == got->u && expected->v == got->v;
    if (!ok && ++mismatches <= 5) {
      ADD_FAILURE() << scene.name << " at " << r.str() << " (" << nesting.name << "): " << describe(ray, tmax)
                    << "\n  brute: "
                    << (expected ? fmt::format("t={} kind={} index={}", expected->t, int(expected->prim.kind),
                                               expected->prim.index)
                                 : "miss")
                    << "\n  grid:  "
                    << (got ? fmt::format("t={} kind={} index={}", got->t, int(got->prim.kind), got->prim.index)
                            : "miss")
                    << " occluded=" << occ;
    }
  }
  EXPECT_EQ(mismatches, 0) << scene.name << " at " << r.str() << " (" << nesting.name << ")";
  return hits;
}

// Every nesting; returns the hits of the default one.
int expectMatchesBruteForce(const GeneratedScene& scene, GridResolution res, int rayCount, std::uint64_t seed) {
  int hits = 0;
  for (const Nesting& n : kNestings) {
    const int h = expectMatchesBruteForce(scene, res, rayCount, seed, n);
    if (n.lambda == kNestedLambda) hits = h;
  }
  return hits;
}

const GridResolution kResolutions[] = {{1, 1, 1}, {0, 0, 0}, {7, 3, 11}, {64, 64, 64}};

TEST(GridOracle, RandomTrianglesMatchBruteForceAtEveryResolution) {
  const auto scene = testing::randomTriangles(2000, 0.04, 11);
  for (const auto& res : kResolutions) EXPECT_GT(expectMatchesBruteForce(scene, res, 4000, 1), 100);
}

TEST(GridOracle, DenseMeshMatchesBruteForce) {
  const auto scene = testing::denseMesh(40, 0);
  for (const auto& res : kResolutions) EXPECT_GT(expectMatchesBruteForce(scene, res, 4000, 2), 100);
}

TEST(GridOracle, TeapotInStadiumMatchesBruteForce) {
  const auto scene = testing::teapotInStadium(30, 1e4);
  for (const auto& res : kResolutions) EXPECT_GT(expectMatchesBruteForce(scene, res, 4000, 3), 100);
}

TEST(GridOracle, SpheresAndEllipsoidsMatchBruteForce) {
  const auto scene = testing::randomSpheres(500, 0.05, 4);
  for (const auto& res : kResolutions) EXPECT_GT(expectMatchesBruteForce(scene, res, 4000, 4), 100);
}

TEST(GridOracle, OpenConesMatchBruteForce) {
  const auto scene = testing::randomCones(400, 5);
  for (const auto& res : kResolutions) EXPECT_GT(expectMatchesBruteForce(scene, res, 4000, 5), 100);
}

TEST(GridOracle, HugeAndDegenerateTrianglesMatchBruteForce) {
  const auto scene = testing::awkwardMix(5);
  for (const auto& res : kResolutions) EXPECT_GT(expectMatchesBruteForce(scene, res, 4000, 5), 100);
}

TEST(GridOracle, SceneFarFromTheOriginMatchesBruteForce) {
  // dog.ray-like magnitudes: a mesh 10^5 units from the origin.
  auto scene = testing::denseMesh(20, 0);
  for (auto& t : scene.triangles) t.p0 += Vec3{1e5, -2e5, 3e4};
  for (const auto& res : kResolutions) EXPECT_GT(expectMatchesBruteForce(scene, res, 2000, 6), 50);
}

TEST(GridOracle, SharedEdgesGiveTheBruteForceTieBreak) {
  // A fan of triangles sharing the vertex at the origin and rays straight at shared edges and
  // the shared vertex: several primitives can report the same t, and the lowest index must win.
  GeneratedScene scene{"fan", {}, {}};
  const int k = 12;
  for (int i = 0; i < k; ++i) {
    const double a0 = 2 * std::numbers::pi * i / k, a1 = 2 * std::numbers::pi * (i + 1) / k;
    scene.triangles.push_back(
        Triangle::fromVertices({0, 0, 0}, {std::cos(a0), std::sin(a0), 0}, {std::cos(a1), std::sin(a1), 0}));
  }
  for (const auto& res : kResolutions) {
    Grid grid;
    grid.build(scene.triangles, scene.spheres, GridSettings{res});
    for (int i = 0; i <= k; ++i) {
      const double a = 2 * std::numbers::pi * i / k;
      for (double radius : {0.0, 0.25, 0.5}) {
        const Ray ray{{radius * std::cos(a), radius * std::sin(a), 3}, {0, 0, -1}};
        const auto expected = bruteForce(scene.triangles, scene.spheres, ray, kInfinity);
        const auto got = grid.intersect(ray, kInfinity, nullptr);
        ASSERT_EQ(expected.has_value(), got.has_value());
        if (expected) {
          EXPECT_EQ(expected->prim, got->prim) << "edge " << i << " radius " << radius;
          EXPECT_EQ(expected->t, got->t);
        }
      }
    }
  }
}

TEST(GridOracle, ConcurrentQueriesAgreeWithSerialOnes) {
  const auto scene = testing::awkwardMix(7);
  Grid grid;
  grid.build(scene.triangles, scene.spheres, GridSettings{});
  const auto rays =
      adversarialRays(grid.bounds(), grid.resolution().nx, grid.resolution().ny, grid.resolution().nz, 4000, 8);
  std::vector<std::optional<Hit>> serial;
  for (const auto& [ray, tmax] : rays) serial.push_back(grid.intersect(ray, tmax, nullptr));
  std::vector<int> mismatches(4, 0);
  {
    std::vector<std::jthread> threads;
    for (int w = 0; w < 4; ++w)
      threads.emplace_back([&, w] {
        TraversalStats stats;
        for (int pass = 0; pass < 3; ++pass)
          for (std::size_t i = 0; i < rays.size(); ++i) {
            const auto h = grid.intersect(rays[i].ray, rays[i].tmax, &stats);
            if (h.has_value() != serial[i].has_value() || (h && (h->t != serial[i]->t || h->prim != serial[i]->prim)))
              ++mismatches[w];
          }
      });
  }
  for (int m : mismatches) EXPECT_EQ(m, 0);
}

TEST(GridOracle, WorldWithPlanesMatchesItsBruteForce) {
  const SceneDesc desc = testing::meshSpheresAndPlanes();
  for (const auto& res : kResolutions) {
    const World world = World::build(desc, GridSettings{res});
    const auto& g = world.grid();
    int mismatches = 0;
    for (const auto& [ray, tmax] :
         adversarialRays(g.bounds(), g.resolution().nx, g.resolution().ny, g.resolution().nz, 3000, 9)) {
      const auto expected = world.intersectBruteForce(ray, tmax);
      const auto got = world.intersect(ray, tmax);
      const bool same = expected.has_value() == got.has_value() &&
                        (!expected || (expected->prim == got->prim && expected->t == got->t));
      mismatches += !same;
      mismatches += world.occluded(ray, tmax) != expected.has_value();
    }
    EXPECT_EQ(mismatches, 0) << res.str();
  }
}

}  // namespace
}  // namespace raygrid
