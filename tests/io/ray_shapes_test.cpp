// The .ray reader's scene commands: group transform math, spheres becoming ellipsoids,
// normals by the inverse transpose, tessellated solids, planes, and sub-scene includes.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "ray_test_support.h"
#include "raygrid/io/ray_reader.h"
#include "raygrid/io/tessellate.h"

namespace raygrid {
namespace {

using testing::rayDataDir;
using testing::readError;
using testing::ScratchDir;

void expectVec(const Vec3& got, const Vec3& want, double eps = 1e-9) {
  EXPECT_NEAR(got.x, want.x, eps);
  EXPECT_NEAR(got.y, want.y, eps);
  EXPECT_NEAR(got.z, want.z, eps);
}

std::string num(double v) { return fmt::format("{:.17g}", v); }
std::string group(const std::string& rows) { return "#group_begin " + rows + "\n"; }
const std::string kScale2x = group("2 0 0 0  0 1 0 0  0 0 1 0  0 0 0 1");

SceneDesc readText(const std::string& text) {
  ScratchDir dir;
  return readRayFile(dir.write("s.ray", text));
}

TEST(RayShapes, NestedGroupsComposeOuterTimesInner) {
  // Outer translates by +1 in x, inner scales by 2: the point (1,0,0) goes to 2, then to 3.
  // Applied the other way round it would land at 4.
  const SceneDesc s =
      readText(group("1 0 0 1  0 1 0 0  0 0 1 0  0 0 0 1") + group("2 0 0 0  0 2 0 0  0 0 2 0  0 0 0 1") +
               "#shape_sphere -1 1 0 0 1\n#group_end\n#group_end\n#shape_sphere -1 1 0 0 1\n");
  ASSERT_EQ(s.spheres.size(), 2u);
  expectVec(s.spheres[0].center, {3, 0, 0});
  EXPECT_FALSE(s.spheres[0].ellipsoid);
  EXPECT_DOUBLE_EQ(s.spheres[0].radius, 2);
  expectVec(s.spheres[1].center, {1, 0, 0});  // after both group_ends: untransformed
  EXPECT_DOUBLE_EQ(s.spheres[1].radius, 1);
}

TEST(RayShapes, NonUniformScaleMakesAnEllipsoid) {
  const SceneDesc s =
      readText(group("0.5 0 0 0  0 1 0 2.5  0 0 0.5 0  0 0 0 1") + "#shape_sphere -1 0 0 0 1.5\n#group_end\n");
  ASSERT_EQ(s.spheres.size(), 1u);
  const SphereDesc& e = s.spheres[0];
  EXPECT_TRUE(e.ellipsoid);
  expectVec(e.center, {0, 2.5, 0});
  EXPECT_DOUBLE_EQ(e.radius, 1.5);
  EXPECT_DOUBLE_EQ(e.linear[0][0], 0.5);
  EXPECT_DOUBLE_EQ(e.linear[1][1], 1.0);
  EXPECT_DOUBLE_EQ(e.linear[2][2], 0.5);
  EXPECT_DOUBLE_EQ(e.linear[0][1], 0.0);
}

TEST(RayShapes, RotationAndUniformScaleKeepAPlainSphere) {
  const double c = std::cos(0.3) * 3, sn = std::sin(0.3) * 3;
  const SceneDesc s =
      readText(group(num(c) + " " + num(-sn) + " 0 1  " + num(sn) + " " + num(c) + " 0 0  0 0 3 0  0 0 0 1") +
               "#shape_sphere -1 0 0 0 2\n#group_end\n");
  ASSERT_EQ(s.spheres.size(), 1u);
  EXPECT_FALSE(s.spheres[0].ellipsoid);
  EXPECT_NEAR(s.spheres[0].radius, 6, 1e-9);
  expectVec(s.spheres[0].center, {1, 0, 0});
}

TEST(RayShapes, NormalsTransformByTheInverseTranspose) {
  // Under x·2 the surface x + y = 0 becomes x/2 + y = 0, whose normal is (1, 2, 0)/√5, not the
  // (2, 1, 0)/√5 that transforming the normal as a direction would give.
  const SceneDesc s = readText("#vertex 0 0 0  1 1 0  0 0\n#vertex 1 -1 0  1 1 0  0 0\n#vertex 0 0 1  0 0 0  0 0\n" +
                               kScale2x + "#shape_triangle -1 0 1 2\n#group_end\n");
  ASSERT_EQ(s.triangles.size(), 1u);
  const TriangleDesc& t = s.triangles[0];
  expectVec(t.v[1].position, {2, -1, 0});
  expectVec(t.v[0].normal, Vec3{1, 2, 0} / std::sqrt(5.0));
  expectVec(t.v[2].normal, {0, 0, 0});  // "use the face normal" survives the transform
}

TEST(RayShapes, PlaneIsPlacedByTheGroup) {
  const SceneDesc s =
      readText(group("1 0 0 0  0 1 0 3  0 0 1 0  0 0 0 1") + "#shape_plane -1 0 0 0  0 5 0\n#group_end\n");
  ASSERT_EQ(s.planes.size(), 1u);
  expectVec(s.planes[0].point, {0, 3, 0});
  expectVec(s.planes[0].normal, {0, 1, 0});
}

TEST(RayShapes, BoxIsTwelveOutwardTriangles) {
  const SceneDesc s = readText("#shape_box -1  1 2 3  2 4 6\n");
  ASSERT_EQ(s.triangles.size(), 12u);
  Vec3 lo(1e9), hi(-1e9);
  for (const TriangleDesc& t : s.triangles) {
    const Vec3 faceN = cross(t.v[1].position - t.v[0].position, t.v[2].position - t.v[0].position);
    const Vec3 centroid = (t.v[0].position + t.v[1].position + t.v[2].position) / 3.0;
    EXPECT_GT(dot(faceN, centroid - Vec3{1, 2, 3}), 0);  // wound to face outward
    EXPECT_GT(dot(faceN, t.v[0].normal), 0);
    for (const auto& v : t.v) lo = vmin(lo, v.position), hi = vmax(hi, v.position);
  }
  expectVec(lo, {0, 0, 0});
  expectVec(hi, {2, 4, 6});
}

TEST(RayShapes, CylinderSixNumberFormIsAlongYWithFullHeight) {
  const SceneDesc s = readText("#shape_cylinder -1  0 1 0  2 4\n");
  ASSERT_EQ(s.triangles.size(), std::size_t(4 * kRoundSegments));
  double ylo = 1e9, yhi = -1e9;
  for (const TriangleDesc& t : s.triangles)
    for (const auto& v : t.v) {
      ylo = std::min(ylo, v.position.y);
      yhi = std::max(yhi, v.position.y);
      EXPECT_LE(std::hypot(v.position.x, v.position.z), 2 + 1e-9);
    }
  EXPECT_DOUBLE_EQ(ylo, -1);
  EXPECT_DOUBLE_EQ(yhi, 3);
  // Side vertices carry the true surface normal: radial, perpendicular to the axis.
  const TriangleDesc& side = s.triangles[0];
  for (const auto& v : side.v) {
    EXPECT_NEAR(v.normal.y, 0, 1e-12);
    expectVec(v.normal, normalize(Vec3{v.position.x, 0, v.position.z}));
  }
}

TEST(RayShapes, CylinderNineNumberFormHasAnAxisAndHalfLength) {
  const SceneDesc s = readText("#shape_cylinder -1  0 0 0  1 0 0  0.5 3\n");
  double xlo = 1e9, xhi = -1e9;
  for (const TriangleDesc& t : s.triangles)
    for (const auto& v : t.v) xlo = std::min(xlo, v.position.x), xhi = std::max(xhi, v.position.x);
  EXPECT_DOUBLE_EQ(xlo, -3);
  EXPECT_DOUBLE_EQ(xhi, 3);
}

TEST(RayShapes, ConeHasItsApexAtTheTop) {
  const SceneDesc s = readText("#shape_cone -1  0 0 0  1 2\n");
  ASSERT_EQ(s.triangles.size(), std::size_t(2 * kRoundSegments));
  const TriangleDesc& side = s.triangles[0];
  expectVec(side.v[2].position, {0, 1, 0});  // apex at cy + h/2
  EXPECT_DOUBLE_EQ(side.v[0].position.y, -1);
  // The side normal leans up by the slope r/h = 1/2.
  EXPECT_NEAR(side.v[0].normal.y, 1 / std::sqrt(5.0), 1e-12);
}

TEST(RayShapes, SolidsFollowTheirGroup) {
  const SceneDesc s = readText(kScale2x + "#shape_box -1 0 0 0 1 1 1\n#group_end\n");
  double xhi = -1e9;
  for (const TriangleDesc& t : s.triangles)
    for (const auto& v : t.v) xhi = std::max(xhi, v.position.x);
  EXPECT_DOUBLE_EQ(xhi, 1);
}

TEST(RayShapes, IncludesResolveRelativeToTheIncludingFile) {
  const SceneDesc s = readRayFile((rayDataDir() / "include" / "main.ray").string());
  // part.ray has one triangle and instances leaf.ray's sphere; main instances part twice.
  ASSERT_EQ(s.triangles.size(), 2u);
  ASSERT_EQ(s.spheres.size(), 2u);
  expectVec(s.triangles[0].v[1].position, {11, 0, 0});
  expectVec(s.triangles[1].v[1].position, {2, 0, 0});
  expectVec(s.spheres[0].center, {10, 0, 5});
  expectVec(s.spheres[1].center, {0, 0, 10});
  EXPECT_DOUBLE_EQ(s.spheres[1].radius, 2);
  EXPECT_EQ(s.spheres[0].material, -1);
  // The sub-scene's material joined the scene's list and its triangles point at it.
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "red");
  EXPECT_EQ(s.triangles[0].material, 0);
  EXPECT_TRUE(s.hasCamera);
}

TEST(RayShapes, SubSceneMaterialsAreRenumbered) {
  ScratchDir dir;
  dir.write("sub.ray", "#material 0 0 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 -1 !green!\n#shape_sphere 0 0 0 0 1\n");
  const std::string top = dir.write("top.ray",
                                    "#material 0 0 0 0 0 0 1 0 0 0 0 0 1 0 0 0 1 -1 !red!\n"
                                    "#ray_file sub.ray\n"
                                    "#material 0 0 0 0 0 0 0 0 1 0 0 0 1 0 0 0 1 -1 !blue!\n"
                                    "#shape_sphere 1 5 0 0 1\n"
                                    "#ray_file_instance 0\n");
  const SceneDesc s = readRayFile(top);
  ASSERT_EQ(s.materials.size(), 3u);
  ASSERT_EQ(s.spheres.size(), 2u);
  EXPECT_EQ(s.materials[std::size_t(s.spheres[0].material)].name, "blue");
  EXPECT_EQ(s.materials[std::size_t(s.spheres[1].material)].name, "green");
}

TEST(RayShapes, InstanceUnderNonUniformScaleMakesEllipsoids) {
  ScratchDir dir;
  dir.write("ball.ray", "#shape_sphere -1 0 0 0 1\n");
  const SceneDesc s =
      readRayFile(dir.write("top.ray", "#ray_file ball.ray\n" + kScale2x + "#ray_file_instance 0\n#group_end\n"));
  ASSERT_EQ(s.spheres.size(), 1u);
  EXPECT_TRUE(s.spheres[0].ellipsoid);
  EXPECT_DOUBLE_EQ(s.spheres[0].linear[0][0], 2);
}

TEST(RayShapes, IncludeCycleIsAnErrorNamingTheChain) {
  const std::string msg = readError((rayDataDir() / "include" / "cycle_a.ray").string());
  EXPECT_NE(msg.find("include cycle"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cycle_a.ray -> "), std::string::npos) << msg;
  EXPECT_NE(msg.find("cycle_b.ray -> "), std::string::npos) << msg;
  EXPECT_NE(msg.find("cycle_b.ray:2:1: error: #ray_file"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cycle_a.ray:1:1: note: included from here"), std::string::npos) << msg;
}

TEST(RayShapes, ErrorInsideAnIncludeShowsTheChain) {
  ScratchDir dir;
  dir.write("inner/bad.ray", "#shape_sphere -1 0 0\n");
  const std::string top = dir.write("top.ray", "// top\n#ray_file inner/bad.ray\n");
  const std::string msg = readError(top);
  EXPECT_NE(msg.find("bad.ray:1:1: error: #shape_sphere: expected 5 numbers (m cx cy cz r), got 3"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find(top + ":2:1: note: included from here"), std::string::npos) << msg;
}

TEST(RayShapes, SubSceneTexturesAreRenumberedAndLightsIgnored) {
  ScratchDir dir;
  dir.write("a.ppm", testing::tinyPpm());
  dir.write("parts/b.ppm", testing::tinyPpm());
  dir.write("parts/sub.ray",
            "#camera 0 0 1  0 0 -1  0 1 0  1\n"
            "#light_point 1 1 1  0 0 0  1 0 0\n"
            "#texture b.ppm\n"
            "#texture ../a.ppm\n"
            "#material 0 0 0 0 0 0 1 1 1 0 0 0 1 0 0 0 1 0 !b!\n"
            "#material 0 0 0 0 0 0 1 1 1 0 0 0 1 0 0 0 1 1 !a!\n"
            "#shape_sphere 0 0 0 0 1\n");
  const std::string top = dir.write("top.ray",
                                    "#texture a.ppm\n"
                                    "#ray_file parts/sub.ray\n"
                                    "#ray_file_instance 0\n");
  const SceneDesc s = readRayFile(top);
  ASSERT_EQ(s.textures.size(), 2u);  // a.ppm is loaded once for both files
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.textures[std::size_t(s.materials[0].texture)].path.find("b.ppm") != std::string::npos, true);
  EXPECT_EQ(s.materials[1].texture, 0);  // ../a.ppm from parts/ is the top file's a.ppm
  EXPECT_TRUE(s.lights.empty());
  EXPECT_FALSE(s.hasCamera);
  EXPECT_TRUE(testing::hasWarning(s, "sub.ray:2:1: warning: #light_point: ignored in an included file"))
      << ::testing::PrintToString(s.warnings);
  EXPECT_TRUE(testing::hasWarning(s, "sub.ray:1:1: warning: #camera: ignored in an included file"));
}

TEST(RayShapes, ZeroSizedShapesAreSkippedWithAWarning) {
  const SceneDesc s = readText(
      "#shape_sphere -1 0 0 0 0\n#shape_box -1 0 0 0 1 0 1\n#shape_cylinder -1 0 0 0 0 1\n#shape_cone -1 0 0 0 1 0\n");
  EXPECT_TRUE(s.spheres.empty());
  EXPECT_TRUE(s.triangles.empty());
  EXPECT_EQ(s.warnings.size(), 4u) << ::testing::PrintToString(s.warnings);
}

TEST(RayShapes, SphericalLightRadiusFollowsAUniformScale) {
  const SceneDesc s =
      readText(group("3 0 0 0  0 3 0 0  0 0 3 0  0 0 0 1") + "#light_point 1 1 1 0 0 0 1 0 0 0.5\n#group_end\n");
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_NEAR(s.lights[0].radius, 1.5, 1e-12);
}

}  // namespace
}  // namespace raygrid
