// The real course files in shared/scenes/public load with the counts their authors wrote, and
// dog.ray (22k lines, 1,679 nested groups) loads fast. Skipped where the folder is absent.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "ray_test_support.h"
#include "raygrid/io/ray_file_parser.h"
#include "raygrid/io/ray_reader.h"

namespace raygrid {
namespace {

namespace fs = std::filesystem;
using testing::publicScenesDir;

#define SKIP_WITHOUT_PUBLIC_SCENES()                                                      \
  do {                                                                                    \
    if (!fs::is_directory(publicScenesDir())) GTEST_SKIP() << "no " << publicScenesDir(); \
  } while (0)

std::string scene(const std::string& rel) { return (publicScenesDir() / rel).string(); }

TEST(RayPublicScenes, EveryFileLoads) {
  SKIP_WITHOUT_PUBLIC_SCENES();
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(publicScenesDir())) {
    if (entry.path().extension() != ".ray") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    SceneDesc s;
    EXPECT_NO_THROW(s = readRayFile(entry.path().string()));
    EXPECT_FALSE(s.triangles.empty() && s.spheres.empty());
    EXPECT_EQ(s.dialect, Dialect::Jhu);  // README: all of them use the JHU/UVA layout
  }
  EXPECT_GE(files, 5);
}

TEST(RayPublicScenes, DogHasItsVerticesAndTriangles) {
  SKIP_WITHOUT_PUBLIC_SCENES();
  const auto start = std::chrono::steady_clock::now();
  const SceneDesc s = readRayFile(scene("uva/dog.ray"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(s.triangles.size(), 3115u);
  EXPECT_TRUE(s.spheres.empty());
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_DOUBLE_EQ(s.materials[0].ior, 1.0);  // written as 0 for an opaque material
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].kind, LightKind::Directional);
  ASSERT_TRUE(s.hasCamera);
  EXPECT_NEAR(s.camera.halfAngle, 0.523599 / 2, 1e-12);
  EXPECT_NEAR(s.camera.eye.x, 213376.241614, 1e-6);
  EXPECT_NE(s.dialectNote.find("detected from 18-number #material"), std::string::npos);
  // The file is cut short inside its last #group_begin, and groups are left open: warnings.
  EXPECT_TRUE(testing::hasWarning(s, "the file ends after 2 of its 16 numbers"));
  EXPECT_TRUE(testing::hasWarning(s, "still open at the end of the file"));
  EXPECT_LT(seconds, 1.0);
}

TEST(RayPublicScenes, DogVertexCountMatchesTheFile) {
  SKIP_WITHOUT_PUBLIC_SCENES();
  SceneDesc s;
  RayReadState state;
  state.scene = &s;
  RayFileParser parser(state, scene("uva/dog.ray"), Dialect::Auto, true);
  parser.parse();
  EXPECT_EQ(parser.vertexCount(), 1618u);
  EXPECT_EQ(parser.geometry().triangles.size(), 3115u);
  // The file's own counts agree with what it defines.
  EXPECT_FALSE(testing::hasWarning(s, "#vertex_num"));
  EXPECT_FALSE(testing::hasWarning(s, "#material_num"));
  EXPECT_FALSE(testing::hasWarning(s, "#light_num"));
}

TEST(RayPublicScenes, TestRayInstancesAnEllipsoidAndAFloor) {
  SKIP_WITHOUT_PUBLIC_SCENES();
  const SceneDesc s = readRayFile(scene("uva/test.ray"));
  ASSERT_EQ(s.spheres.size(), 1u);
  ASSERT_EQ(s.triangles.size(), 2u);
  const SphereDesc& e = s.spheres[0];
  EXPECT_TRUE(e.ellipsoid);  // under the scale 0.5, 1, 0.5
  EXPECT_DOUBLE_EQ(e.center.y, 2.5);
  EXPECT_DOUBLE_EQ(e.radius, 1.0);
  EXPECT_DOUBLE_EQ(e.linear[0][0], 0.5);
  EXPECT_DOUBLE_EQ(e.linear[1][1], 1.0);
  // The floor is rotated 45° and scaled by √2 about y: (2, 0, 2) goes to (4, 0, 0).
  const Vec3 p = s.triangles[0].v[1].position;
  EXPECT_NEAR(p.x, 4, 1e-12);
  EXPECT_NEAR(p.z, 0, 1e-12);
  ASSERT_EQ(s.materials.size(), 2u);
  const MaterialDesc& glass = s.materials[std::size_t(e.material)];
  EXPECT_DOUBLE_EQ(glass.transmission.x, 0.75);
  EXPECT_DOUBLE_EQ(glass.ior, 1.05);
  EXPECT_DOUBLE_EQ(s.camera.halfAngle, 0.523 / 2);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_NEAR(length(s.lights[0].direction), 1.0, 1e-12);
}

TEST(RayPublicScenes, TrianglesRayHasThreeTexturedTriangles) {
  SKIP_WITHOUT_PUBLIC_SCENES();
  const SceneDesc s = readRayFile(scene("jhu/triangles.ray"));
  ASSERT_EQ(s.triangles.size(), 3u);
  ASSERT_EQ(s.textures.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(s.textures[std::size_t(i)].image.width, 64);
    EXPECT_EQ(s.materials[std::size_t(s.triangles[std::size_t(i)].material)].texture, i);
    EXPECT_TRUE(s.triangles[std::size_t(i)].hasUv);
  }
  EXPECT_EQ(s.triangles[0].v[2].uv, (Vec2{0.5, 0}));
  EXPECT_FALSE(s.hasCamera);
}

TEST(RayPublicScenes, SubScenesOfTestRayLoadOnTheirOwn) {
  SKIP_WITHOUT_PUBLIC_SCENES();
  const SceneDesc ball = readRayFile(scene("uva/sphere.ray"));
  ASSERT_EQ(ball.spheres.size(), 1u);
  EXPECT_FALSE(ball.spheres[0].ellipsoid);
  EXPECT_DOUBLE_EQ(ball.spheres[0].radius, 1.0);
  EXPECT_TRUE(ball.triangles.empty());
  const SceneDesc floor = readRayFile(scene("uva/square.ray"));
  EXPECT_EQ(floor.triangles.size(), 2u);
  EXPECT_TRUE(floor.spheres.empty());
  EXPECT_TRUE(floor.warnings.empty()) << ::testing::PrintToString(floor.warnings);
}

}  // namespace
}  // namespace raygrid
