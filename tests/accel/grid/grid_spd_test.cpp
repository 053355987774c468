// The grid against brute force on SPD scenes as the NFF reader loads them (cones tessellated, and
// exact): the scene's own camera, rays towards its lights and random bounces, through World.
#include <gtest/gtest.h>

#include <filesystem>

#include "raygrid/accel/world.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/render/camera.h"
#include "test_scenes.h"

namespace raygrid {
namespace {

void expectSceneMatchesBruteForce(const char* file, int size, const LoadOptions& options = {}) {
  const std::filesystem::path path = std::filesystem::path(RAYGRID_SHARED_SCENES) / "spd" / file;
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  const SceneDesc desc = loadScene(path.string(), options);
  if (options.nffConeSegments == 0) {
    EXPECT_GT(desc.cones.size(), 1000u) << file;
  }
  for (const GridResolution res : {GridResolution{}, GridResolution{13, 5, 9}}) {
    const World world = World::build(desc, GridSettings{res});
    const Camera cam(desc.hasCamera ? desc.camera : frameBox(world.bounds()), size, size);
    testing::Draw d(17);
    int mismatches = 0, hits = 0;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const Ray eye = cam.pixelCentreRay(x, y);
        const auto expected = world.intersectBruteForce(eye, kInfinity);
        const auto got = world.intersect(eye, kInfinity);
        const bool same = expected.has_value() == got.has_value() &&
                          (!expected || (expected->prim == got->prim && expected->t == got->t &&
                                         expected->u == got->u && expected->v == got->v));
        mismatches += !same;
        if (!expected) continue;
        ++hits;
        // From just before the hit point: towards each light, and in a random direction.
        const Vec3 p = eye.at(expected->t * (1 - 1e-9));
        for (const auto& light : desc.lights) {
          const Ray shadow{p, light.position - p};
          mismatches += world.occluded(shadow, 1) != world.intersectBruteForce(shadow, 1).has_value();
        }
        const Ray bounce{p, d.direction()};
        const auto eb = world.intersectBruteForce(bounce, kInfinity);
        const auto gb = world.intersect(bounce, kInfinity);
        mismatches += eb.has_value() != gb.has_value() || (eb && (eb->prim != gb->prim || eb->t != gb->t));
      }
    EXPECT_EQ(mismatches, 0) << file << " at " << world.grid().resolution().str();
    EXPECT_GT(hits, size * size / 10) << file;
  }
}

TEST(GridSpd, BallsMatchBruteForce) { expectSceneMatchesBruteForce("balls_size3.nff", 48); }
TEST(GridSpd, TeapotMatchesBruteForce) { expectSceneMatchesBruteForce("teapot_size6.nff", 48); }
TEST(GridSpd, MountainMatchesBruteForce) { expectSceneMatchesBruteForce("mount_size6.nff", 40); }
TEST(GridSpd, GearsMatchBruteForce) { expectSceneMatchesBruteForce("gears_size4.nff.xz", 24); }
// Exact open cones (--nff-cones 0) ride in the spheres' slot of the grid.
TEST(GridSpd, RingsWithExactConesMatchBruteForce) {
  expectSceneMatchesBruteForce("rings_size7.nff", 32, LoadOptions{Dialect::Auto, 0});
}
TEST(GridSpd, TreeWithExactConesMatchBruteForce) {
  expectSceneMatchesBruteForce("tree_size11.nff", 32, LoadOptions{Dialect::Auto, 0});
}

}  // namespace
}  // namespace raygrid
