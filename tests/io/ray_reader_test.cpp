// The .ray reader's header commands: dialect detection, both material layouts, both camera
// conventions, every light form, textures, vertices, counts and the first-wins rules.
#include "raygrid/io/ray_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "ray_test_support.h"
#include "raygrid/io/ray_file_parser.h"

namespace raygrid {
namespace {

using testing::hasWarning;
using testing::rayDataDir;
using testing::ScratchDir;

constexpr double kEps = 1e-12;

void expectVec(const Vec3& got, const Vec3& want, double eps = kEps) {
  EXPECT_NEAR(got.x, want.x, eps);
  EXPECT_NEAR(got.y, want.y, eps);
  EXPECT_NEAR(got.z, want.z, eps);
}

const char* kJhuMaterial =
    "#material 0.01 0.02 0.03  0.1 0.2 0.3  0.4 0.5 0.6  0.7 0.8 0.9  50  0.25 0.5 0.75  1.33 -1 !jhu!\n";

TEST(RayReader, PrincetonFileIsDetectedFromSixteenNumberMaterials) {
  const SceneDesc s = readRayFile((rayDataDir() / "princeton.ray").string());
  EXPECT_EQ(s.dialect, Dialect::Princeton);
  EXPECT_NE(s.dialectNote.find("dialect: princeton (detected from 16-number #material at"), std::string::npos)
      << s.dialectNote;
  EXPECT_NE(s.dialectNote.find("princeton.ray:10"), std::string::npos) << s.dialectNote;
  ASSERT_EQ(s.materials.size(), 2u);
  const MaterialDesc& m = s.materials[0];
  EXPECT_EQ(m.name, "shiny");
  expectVec(m.ambient, {0.1, 0.1, 0.1});
  expectVec(m.diffuse, {0.7, 0.6, 0.5});
  expectVec(m.specular, {0.3, 0.3, 0.3});
  expectVec(m.emissive, {0, 0, 0});
  EXPECT_DOUBLE_EQ(m.shininess, 32.0);  // 128 · ks
  expectVec(m.transmission, {0.5, 0.5, 0.5});
  EXPECT_DOUBLE_EQ(m.ior, 1.5);
  EXPECT_EQ(m.texture, -1);
  // A material spread over lines, name on its own line.
  EXPECT_EQ(s.materials[1].name, "glow");
  expectVec(s.materials[1].emissive, {0.1, 0.2, 0.3});
  EXPECT_DOUBLE_EQ(s.materials[1].shininess, 64.0);
}

TEST(RayReader, PrincetonCameraAngleIsTheHalfAngle) {
  const SceneDesc s = readRayFile((rayDataDir() / "princeton.ray").string());
  ASSERT_TRUE(s.hasCamera);
  EXPECT_DOUBLE_EQ(s.camera.halfAngle, 0.4);
  expectVec(s.camera.eye, {0, 0, 10});
  expectVec(s.camera.dir, {0, 0, -1});
  expectVec(s.background, {0.1, 0.2, 0.3});
  expectVec(s.ambient, {0.05, 0.05, 0.05});
  ASSERT_EQ(s.spheres.size(), 2u);
  EXPECT_EQ(s.spheres[1].material, 1);
}

TEST(RayReader, JhuMaterialLayoutAndFullCameraAngle) {
  ScratchDir dir;
  const std::string path = dir.write("jhu.ray", std::string("#camera 0 0 5  0 0 -1  0 2 0  1.2\n") + kJhuMaterial);
  const SceneDesc s = readRayFile(path);
  EXPECT_EQ(s.dialect, Dialect::Jhu);
  EXPECT_NE(s.dialectNote.find("dialect: jhu (detected from 18-number #material at " + path + ":2)"), std::string::npos)
      << s.dialectNote;
  EXPECT_DOUBLE_EQ(s.camera.halfAngle, 0.6);  // the camera came before the material that decided
  expectVec(s.camera.up, {0, 1, 0});          // normalized
  ASSERT_EQ(s.materials.size(), 1u);
  const MaterialDesc& m = s.materials[0];
  EXPECT_EQ(m.name, "jhu");
  expectVec(m.emissive, {0.01, 0.02, 0.03});
  expectVec(m.ambient, {0.1, 0.2, 0.3});
  expectVec(m.diffuse, {0.4, 0.5, 0.6});
  expectVec(m.specular, {0.7, 0.8, 0.9});
  EXPECT_DOUBLE_EQ(m.shininess, 50.0);
  expectVec(m.transmission, {0.25, 0.5, 0.75});
  EXPECT_DOUBLE_EQ(m.ior, 1.33);
  EXPECT_DOUBLE_EQ(m.gloss, 0.0);
}

TEST(RayReader, FileWithoutMaterialsDefaultsToJhu) {
  ScratchDir dir;
  const SceneDesc s = readRayFile(dir.write("bare.ray", "#camera 0 0 5  0 0 -1  0 1 0  1.0\n"));
  EXPECT_EQ(s.dialect, Dialect::Jhu);
  EXPECT_NE(s.dialectNote.find("dialect: jhu (default"), std::string::npos) << s.dialectNote;
  EXPECT_DOUBLE_EQ(s.camera.halfAngle, 0.5);
}

TEST(RayReader, OptionForcesTheDialectAndItsCameraConvention) {
  ScratchDir dir;
  const std::string path = dir.write("jhu.ray", std::string("#camera 0 0 5  0 0 -1  0 1 0  0.7\n") + kJhuMaterial);
  const SceneDesc s = readRayFile(path, RayReadOptions{Dialect::Princeton});
  EXPECT_EQ(s.dialect, Dialect::Princeton);
  EXPECT_EQ(s.dialectNote, "dialect: princeton (forced by option)");
  EXPECT_DOUBLE_EQ(s.camera.halfAngle, 0.7);
  // The material is still read by its count, with a warning that it disagrees.
  EXPECT_DOUBLE_EQ(s.materials[0].shininess, 50.0);
  EXPECT_TRUE(hasWarning(s, "18-number layout in a file read as princeton")) << ::testing::PrintToString(s.warnings);

  const SceneDesc p = readRayFile((rayDataDir() / "princeton.ray").string(), RayReadOptions{Dialect::Jhu});
  EXPECT_EQ(p.dialect, Dialect::Jhu);
  EXPECT_DOUBLE_EQ(p.camera.halfAngle, 0.2);
}

TEST(RayReader, IncludedFileWithoutMaterialsInheritsTheDialect) {
  ScratchDir dir;
  const std::string path = dir.write("leaf.ray", "#shape_sphere -1 0 0 0 1\n");
  for (Dialect parent : {Dialect::Princeton, Dialect::Jhu}) {
    SceneDesc scene;
    RayReadState state;
    state.scene = &scene;
    RayFileParser parser(state, path, parent, false);
    parser.parse();
    EXPECT_EQ(parser.dialect(), parent);
    EXPECT_NE(parser.dialectNote().find("inherited"), std::string::npos) << parser.dialectNote();
  }
}

TEST(RayReader, ClassicLightsWithAttenuationAndSpotCone) {
  const SceneDesc s = readRayFile((rayDataDir() / "princeton.ray").string());
  ASSERT_EQ(s.lights.size(), 3u);
  const LightDesc& d = s.lights[0];
  EXPECT_EQ(d.kind, LightKind::Directional);
  expectVec(d.diffuse, {1, 1, 1});
  expectVec(d.direction, {0, -1, 0});
  const LightDesc& p = s.lights[1];
  EXPECT_EQ(p.kind, LightKind::Point);
  expectVec(p.diffuse, {0.5, 0.5, 0.5});
  expectVec(p.specular, {0.5, 0.5, 0.5});
  expectVec(p.ambient, {0, 0, 0});
  expectVec(p.position, {0, 5, 0});
  EXPECT_DOUBLE_EQ(p.constantAtten, 1);
  EXPECT_DOUBLE_EQ(p.linearAtten, 0.1);
  EXPECT_DOUBLE_EQ(p.quadraticAtten, 0.01);
  EXPECT_DOUBLE_EQ(p.radius, 0);
  const LightDesc& sp = s.lights[2];
  EXPECT_EQ(sp.kind, LightKind::Spot);
  expectVec(sp.diffuse, {1, 0.9, 0.8});
  expectVec(sp.position, {0, 10, 0});
  expectVec(sp.direction, {0, -1, 0});
  EXPECT_DOUBLE_EQ(sp.spotCutoff, 0.6);
  EXPECT_DOUBLE_EQ(sp.spotDropoff, 2);
}

TEST(RayReader, LaterJhuLightFormsAndRadiusExtension) {
  const SceneDesc s = readRayFile((rayDataDir() / "jhu_lights.ray").string());
  ASSERT_EQ(s.lights.size(), 7u);
  for (int i = 0; i < 5; ++i) {
    SCOPED_TRACE(i);
    expectVec(s.lights[i].ambient, {0.1, 0.1, 0.1});
    expectVec(s.lights[i].diffuse, {0.2, 0.3, 0.4});
    expectVec(s.lights[i].specular, {0.5, 0.6, 0.7});
  }
  EXPECT_EQ(s.lights[0].kind, LightKind::Directional);
  expectVec(s.lights[0].direction, {0, 0, -1});  // normalized
  EXPECT_EQ(s.lights[1].kind, LightKind::Point);
  expectVec(s.lights[1].position, {1, 2, 3});
  EXPECT_DOUBLE_EQ(s.lights[1].linearAtten, 0.5);
  EXPECT_DOUBLE_EQ(s.lights[1].quadraticAtten, 0.25);
  EXPECT_DOUBLE_EQ(s.lights[1].radius, 0);
  EXPECT_DOUBLE_EQ(s.lights[2].radius, 0.75);
  EXPECT_EQ(s.lights[3].kind, LightKind::Spot);
  expectVec(s.lights[3].direction, {0, -1, 0});
  EXPECT_DOUBLE_EQ(s.lights[3].spotCutoff, 0.5);
  EXPECT_DOUBLE_EQ(s.lights[3].spotDropoff, 4);
  EXPECT_DOUBLE_EQ(s.lights[3].radius, 0);
  EXPECT_DOUBLE_EQ(s.lights[4].radius, 0.25);
  // Classic forms with the trailing radius.
  EXPECT_EQ(s.lights[5].kind, LightKind::Point);
  expectVec(s.lights[5].diffuse, {1, 1, 1});
  EXPECT_DOUBLE_EQ(s.lights[5].radius, 2.5);
  EXPECT_EQ(s.lights[6].kind, LightKind::Spot);
  EXPECT_DOUBLE_EQ(s.lights[6].spotCutoff, 0.3);
  EXPECT_DOUBLE_EQ(s.lights[6].radius, 0.125);
}

TEST(RayReader, LightsUnderAGroupAreTransformed) {
  ScratchDir dir;
  const SceneDesc s = readRayFile(dir.write("g.ray",
                                            "#group_begin 1 0 0 5  0 1 0 0  0 0 1 0  0 0 0 1\n"
                                            "#light_point 1 1 1  1 0 0  1 0 0\n"
                                            "#group_end\n"));
  ASSERT_EQ(s.lights.size(), 1u);
  expectVec(s.lights[0].position, {6, 0, 0});
}

TEST(RayReader, TextureIsLoadedRelativeToTheSceneFolder) {
  ScratchDir dir;
  dir.write("maps/tex.ppm", testing::tinyPpm());
  const std::string path = dir.write("textured.ray",
                                     "#texture maps/tex.ppm\n"
                                     "#material 0 0 0  0.1 0.1 0.1  1 1 1  0 0 0  1  0 0 0  1  0 !t!\n"
                                     "#vertex 0 0 0  0 0 0  0.25 0.5\n"
                                     "#vertex 1 0 0  0 0 0  0 0\n"
                                     "#vertex 0 1 0  0 0 0  0 0\n"
                                     "#shape_triangle 0 0 1 2\n"
                                     "#shape_triangle -1 1 2 1\n");
  const SceneDesc s = readRayFile(path);
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].image.width, 2);
  EXPECT_EQ(s.textures[0].image.height, 2);
  EXPECT_NEAR(s.textures[0].image.at(0, 0).x, 1.0, 1e-6);  // top-left texel is red
  EXPECT_EQ(s.materials[0].texture, 0);
  ASSERT_EQ(s.triangles.size(), 2u);
  EXPECT_TRUE(s.triangles[0].hasUv);
  EXPECT_EQ(s.triangles[0].v[0].uv, (Vec2{0.25, 0.5}));
  EXPECT_FALSE(s.triangles[1].hasUv);  // default material, coordinates all zero
}

TEST(RayReader, VerticesKeepTheirCoordinatesAndNormalizeNormals) {
  ScratchDir dir;
  const SceneDesc s = readRayFile(dir.write("v.ray",
                                            "#vertex 1 2 3  0 0 2  0.1 0.9\n"
                                            "#vertex 4 5 6  0 0 0  -1.5 2\n"
                                            "#vertex 7 8 9  3 4 0  0 0\n"
                                            "#shape_triangle -1 0 1 2\n"));
  ASSERT_EQ(s.triangles.size(), 1u);
  const TriangleDesc& t = s.triangles[0];
  EXPECT_EQ(t.material, -1);
  expectVec(t.v[0].position, {1, 2, 3});
  expectVec(t.v[0].normal, {0, 0, 1});
  expectVec(t.v[1].normal, {0, 0, 0});  // zero: use the face normal
  expectVec(t.v[2].normal, {0.6, 0.8, 0});
  EXPECT_EQ(t.v[1].uv, (Vec2{-1.5, 2}));  // as given, not wrapped
  EXPECT_TRUE(t.hasUv);
}

TEST(RayReader, FirstCameraBackgroundAndAmbientWin) {
  ScratchDir dir;
  const std::string path = dir.write("twice.ray",
                                     "#camera 0 0 5  0 0 -1  0 1 0  1\n"
                                     "#background 1 0 0\n"
                                     "#ambient 0 1 0\n"
                                     "#camera 9 9 9  0 0 -1  0 1 0  1\n"
                                     "#background 0 0 1\n"
                                     "#ambient 0 0 1\n");
  const SceneDesc s = readRayFile(path);
  expectVec(s.camera.eye, {0, 0, 5});
  expectVec(s.background, {1, 0, 0});
  expectVec(s.ambient, {0, 1, 0});
  EXPECT_TRUE(hasWarning(s, path + ":4:1: warning: #camera: ignored")) << ::testing::PrintToString(s.warnings);
  EXPECT_TRUE(hasWarning(s, path + ":5:1: warning: #background: ignored"));
  EXPECT_TRUE(hasWarning(s, path + ":6:1: warning: #ambient: ignored"));
}

TEST(RayReader, NoCameraLeavesHasCameraFalse) {
  ScratchDir dir;
  const SceneDesc s = readRayFile(dir.write("nocam.ray", "#shape_sphere -1 0 0 0 1\n"));
  EXPECT_FALSE(s.hasCamera);
  EXPECT_EQ(s.spheres.size(), 1u);
}

TEST(RayReader, LenientUnknownCommandsAndWrongCountsAreLocatedWarnings) {
  ScratchDir dir;
  const std::string path = dir.write("warn.ray",
                                     "#light_num 2\n"
                                     "#vertex_num 5\n"
                                     "#frobnicate 1 2 3\n"
                                     "#light_dir 1 1 1  0 -1 0\n"
                                     "#frobnicate 4\n"
                                     "#vertex 0 0 0 0 0 0 0 0\n"
                                     "#shape_sphere -1 0 0 0 1\n");
  RayReadOptions lenient;
  lenient.lenient = true;  // tests/io/ray_unknown_command_test.cpp: strict reading fails instead
  const SceneDesc s = readRayFile(path, lenient);
  EXPECT_EQ(s.spheres.size(), 1u);
  EXPECT_EQ(s.lights.size(), 1u);
  EXPECT_TRUE(hasWarning(s, path + ":3:1: warning: #frobnicate: unknown command"))
      << ::testing::PrintToString(s.warnings);
  EXPECT_FALSE(hasWarning(s, path + ":5:1"));  // warned once per command name
  EXPECT_TRUE(hasWarning(s, path + ":1:1: warning: #light_num: says 2, but the file defines 1 lights"));
  EXPECT_TRUE(hasWarning(s, path + ":2:1: warning: #vertex_num: says 5, but the file defines 1 vertices"));
}

TEST(RayReader, CommentsAndArgumentsAcrossLines) {
  ScratchDir dir;
  const SceneDesc s = readRayFile(dir.write("c.ray",
                                            "// a comment with #shape_sphere -1 0 0 0 9 inside\n"
                                            "#shape_sphere -1 // material\n"
                                            "  1 2 3 // centre\n"
                                            "  4\n"
                                            "#shape_sphere -1 0 0 0 1// glued comment\n"));
  ASSERT_EQ(s.spheres.size(), 2u);
  expectVec(s.spheres[0].center, {1, 2, 3});
  EXPECT_DOUBLE_EQ(s.spheres[0].radius, 4);
}

TEST(RayReader, GlossExtensionFollowsTheMaterialName) {
  ScratchDir dir;
  const SceneDesc s = readRayFile(dir.write("gloss.ray",
                                            "#material 0 0 0 0 0 0 1 1 1 0.5 0.5 0.5 20 0 0 0 1 -1 !brushed! 0.05\n"
                                            "#material 0 0 0 0 0 0 1 1 1 0.5 0.5 0.5 0.2 0 1 -1 plain 0.1\n"));
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].name, "brushed");
  EXPECT_DOUBLE_EQ(s.materials[0].gloss, 0.05);
  EXPECT_EQ(s.materials[1].name, "plain");  // any word ends the numbers
  EXPECT_DOUBLE_EQ(s.materials[1].gloss, 0.1);
}

TEST(RayReader, GluedKeywordsFromConcatenatedFilesAreSplit) {
  ScratchDir dir;
  const SceneDesc s = readRayFile(dir.write("glued.ray",
                                            "#group_begin 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n"
                                            "#group_end#shape_sphere -1 0 0 0 1\n"));
  EXPECT_EQ(s.spheres.size(), 1u);
  EXPECT_TRUE(s.warnings.empty()) << ::testing::PrintToString(s.warnings);
}

TEST(RayReader, AnimationCommandsAreReadAsPlainGroupsWithAWarning) {
  ScratchDir dir;
  const std::string path = dir.write("anim.ray",
                                     "#key_file_num 1\n"
                                     "#key_file walk.key\n"
                                     "#group_begin 1 0 0 2  0 1 0 0  0 0 1 0  0 0 0 1\n"
                                     "#joint_begin RotateX elbow\n"
                                     "#shape_sphere -1 1 0 0 1\n"
                                     "#joint_end\n"
                                     "#group_end\n");
  const SceneDesc s = readRayFile(path);
  ASSERT_EQ(s.spheres.size(), 1u);
  expectVec(s.spheres[0].center, {3, 0, 0});
  EXPECT_TRUE(hasWarning(s, "animation is not supported")) << ::testing::PrintToString(s.warnings);
}

TEST(RayReader, EmptyFileIsAnEmptySceneWithAWarning) {
  ScratchDir dir;
  const SceneDesc s = readRayFile(dir.write("empty.ray", "  // nothing but a comment\n"));
  EXPECT_TRUE(s.triangles.empty());
  EXPECT_FALSE(s.hasCamera);
  EXPECT_TRUE(hasWarning(s, "no commands"));
}

TEST(RayReader, MixedMaterialLayoutsAreReadByCountWithAWarning) {
  ScratchDir dir;
  const SceneDesc s = readRayFile(
      dir.write("mixed.ray", std::string(kJhuMaterial) + "#material 0 0 0 1 1 1 0 0 0 0 0 0 0.5 0 1 -1 !p!\n"));
  EXPECT_EQ(s.dialect, Dialect::Jhu);
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_DOUBLE_EQ(s.materials[1].shininess, 64.0);
  expectVec(s.materials[1].diffuse, {1, 1, 1});
  EXPECT_TRUE(hasWarning(s, "mixed.ray:2:1: warning: #material: 16-number layout in a file read as jhu"));
}

TEST(RayReader, SpotCutoffOverPiIsClampedWithAWarning) {
  ScratchDir dir;
  const SceneDesc s = readRayFile(dir.write("spot.ray", "#light_spot 1 1 1  0 0 0  0 0 -1  1 0 0  45 1\n"));
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_NEAR(s.lights[0].spotCutoff, std::numbers::pi, 1e-15);
  EXPECT_TRUE(hasWarning(s, "angles are in radians"));
}

TEST(RayReader, WindowsLineEndingsAndTabsAreWhiteSpace) {
  ScratchDir dir;
  const std::string path = dir.write("crlf.ray", "#shape_sphere\t-1\r\n\t1 2 3\r\n 4\r\n#shape_sphere -1 0 0 0 x\r\n");
  const std::string msg = testing::readError(path);
  EXPECT_NE(msg.find(path + ":4:24: error: #shape_sphere: malformed number 'x'\n  #shape_sphere -1 0 0 0 x\n"),
            std::string::npos)
      << msg;
  const SceneDesc s = readRayFile(dir.write("ok.ray", "#shape_sphere\t-1\r\n\t1 2 3\r\n 4\r\n"));
  ASSERT_EQ(s.spheres.size(), 1u);
  EXPECT_DOUBLE_EQ(s.spheres[0].radius, 4);
}

}  // namespace
}  // namespace raygrid
