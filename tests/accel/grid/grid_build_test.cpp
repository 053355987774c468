// The grid's build gives one grid whatever the thread count and whichever of its serial or parallel
// paths each phase takes: Grid::digest() of builds in arenas of one thread (every phase serial) and
// of two (the phases above their size thresholds parallel) on generated and SPD scenes.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "raygrid/accel/grid/grid.h"
#include "raygrid/accel/world.h"
#include "raygrid/io/scene_loader.h"
#include "test_scenes.h"

namespace raygrid {
namespace {

// Gets the arena's threads running together (for up to a second), so that the build's chunks
// right after are shared between them and cells filled by both interleave: the sort that puts
// them back in key order must run.
void wakeWorkers(int threads) {
  std::atomic<int> arrived{0};
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  tbb::parallel_for(0, threads, [&](int) {
    ++arrived;
    while (arrived.load() < threads && std::chrono::steady_clock::now() < until) std::this_thread::yield();
  });
}

std::uint64_t digestIn(int threads, const std::vector<Triangle>& triangles, const std::vector<Sphere>& spheres,
                       const GridSettings& settings = {}) {
  tbb::task_arena arena(threads);
  std::uint64_t d = 0;
  arena.execute([&] {
    if (threads > 1) wakeWorkers(threads);
    Grid grid;
    grid.build(triangles, spheres, settings);
    d = grid.digest();
  });
  return d;
}

// Large enough for every phase to pass its serial threshold: the chunks of primitives, the top
// cells and the leaves are shared between the threads.
testing::GeneratedScene mixedScene() {
  testing::GeneratedScene scene = testing::randomTriangles(60000, 0.01, 5);
  const testing::GeneratedScene balls = testing::randomSpheres(3000, 0.004, 6);
  scene.spheres = balls.spheres;
  // A crowded corner: nested grids and blocked leaves.
  const testing::GeneratedScene dense = testing::randomTriangles(20000, 0.002, 7);
  for (Triangle t : dense.triangles)
    scene.triangles.push_back(Triangle::fromVertices(t.p0 * 0.1, (t.p0 + t.e1) * 0.1, (t.p0 + t.e2) * 0.1));
  return scene;
}

TEST(GridBuild, OneThreadAndTwoBuildTheSameGrid) {
  const testing::GeneratedScene scene = mixedScene();
  for (const GridSettings& settings : {GridSettings{}, GridSettings{GridResolution{40, 40, 40}},
                                       GridSettings{GridResolution{}, std::size_t(4) << 30, 0, 0}}) {
    SCOPED_TRACE(settings.resolution.str() + (settings.nestedLambda > 0 ? " nested" : " flat"));
    const std::uint64_t one = digestIn(1, scene.triangles, scene.spheres, settings);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(one, digestIn(2, scene.triangles, scene.spheres, settings));
  }
}

TEST(GridBuild, OneThreadAndTwoBuildTheSameGridOnSpdScenes) {
  int found = 0;
  for (const char* file : {"teapot_size6.nff", "balls_size4.nff", "gears_size4.nff.xz", "tetra_size6.nff"}) {
    const std::filesystem::path path = std::filesystem::path(RAYGRID_SHARED_SCENES) / "spd" / file;
    if (!std::filesystem::exists(path)) continue;
    ++found;
    const World world = World::build(loadScene(path.string()));
    const std::vector<Triangle> triangles(world.triangles().begin(), world.triangles().end());
    const std::vector<Sphere> spheres(world.spheres().begin(), world.spheres().end());
    const std::uint64_t one = digestIn(1, triangles, spheres);
    EXPECT_EQ(one, digestIn(2, triangles, spheres)) << file;
    // World's own grid is the same build.
    EXPECT_EQ(one, world.grid().digest()) << file;
  }
  if (found == 0) GTEST_SKIP() << "no SPD scenes";
}

// What makes the two tests above worth anything: a digest that sees a small change.
TEST(GridBuild, TheDigestSeesOneMovedTriangleAndAnotherResolution) {
  testing::GeneratedScene scene = testing::randomTriangles(5000, 0.02, 9);
  const std::uint64_t before = digestIn(1, scene.triangles, scene.spheres);
  EXPECT_EQ(before, digestIn(1, scene.triangles, scene.spheres));
  EXPECT_NE(before, digestIn(1, scene.triangles, scene.spheres, GridSettings{GridResolution{20, 21, 22}}));
  const Triangle& t = scene.triangles[1234];
  scene.triangles[1234] = Triangle::fromVertices(t.p0 + Vec3(0.05, 0, 0), t.p0 + t.e1, t.p0 + t.e2);
  EXPECT_NE(before, digestIn(1, scene.triangles, scene.spheres));
}

}  // namespace
}  // namespace raygrid
