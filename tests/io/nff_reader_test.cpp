// NFF reading: every command and its mapping onto SceneDesc, ear clipping of concave faces,
// located errors, and the SPD files with the counts of their README.
#include "raygrid/io/nff_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "raygrid/io/polygon_triangulation.h"
#include "raygrid/io/scene_error.h"
#include "raygrid/io/scene_loader.h"

namespace raygrid {
namespace {

namespace fs = std::filesystem;

SceneDesc parse(const std::string& text) { return readNffText(text, "test.nff"); }

std::string errorOf(const std::string& text) {
  try {
    parse(text);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(NffReader, ViewBlockGivesCameraAndResolution) {
  const SceneDesc s = parse("v\nfrom 1 2 3\nat 1 2 0\nup 0 1 0\nangle 45\nhither 0.01\nresolution 640 480\n");
  ASSERT_TRUE(s.hasCamera);
  EXPECT_EQ(s.camera.eye, Vec3(1, 2, 3));
  EXPECT_EQ(s.camera.dir, Vec3(0, 0, -1));
  EXPECT_EQ(s.camera.up, Vec3(0, 1, 0));
  EXPECT_DOUBLE_EQ(s.camera.halfAngle, 22.5 * std::numbers::pi / 180);
  EXPECT_TRUE(s.camera.angleSpansPixelCentres);
  EXPECT_EQ(s.imageWidth, 640);
  EXPECT_EQ(s.imageHeight, 480);
  EXPECT_EQ(s.sourcePath, "test.nff");
}

TEST(NffReader, NoViewMeansNoCamera) {
  const SceneDesc s = parse("s 0 0 0 1\n");
  EXPECT_FALSE(s.hasCamera);
  EXPECT_EQ(s.imageWidth, 0);
}

TEST(NffReader, BackgroundColour) { EXPECT_EQ(parse("b 0.1 0.2 0.3\n").background, Color(0.1, 0.2, 0.3)); }

TEST(NffReader, UncolouredLightsShareOneOverSqrtCount) {
  const SceneDesc s = parse("l 1 2 3\nl 4 5 6\nl 7 8 9\n");
  ASSERT_EQ(s.lights.size(), 3u);
  const double k = 1 / std::sqrt(3.0);
  for (const LightDesc& l : s.lights) {
    EXPECT_EQ(l.kind, LightKind::Point);
    EXPECT_DOUBLE_EQ(l.diffuse.x, k);
    EXPECT_EQ(l.diffuse, l.specular);
    EXPECT_EQ(l.constantAtten, 1);
    EXPECT_EQ(l.linearAtten, 0);
    EXPECT_EQ(l.quadraticAtten, 0);
  }
  EXPECT_EQ(s.lights[1].position, Vec3(4, 5, 6));
}

TEST(NffReader, ColouredLightsKeepTheirColourAndCountTowardsTheShare) {
  // Lights may be given with a colour; the next command starts with a letter.
  const SceneDesc s = parse("l 1 2 3 0.5 0.25 1\nl 0 0 0\ns 0 0 0 1\n");
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].diffuse, Color(0.5, 0.25, 1));
  EXPECT_EQ(s.lights[0].specular, Color(0.5, 0.25, 1));
  EXPECT_DOUBLE_EQ(s.lights[1].diffuse.y, 1 / std::sqrt(2.0));
}

TEST(NffReader, MaterialMapsOntoPhong) {
  const SceneDesc s = parse("s 0 0 0 1\nf 1 0.5 0.25 0.8 0.3 20 0.4 1.5\ns 1 1 1 2\n");
  ASSERT_EQ(s.materials.size(), 1u);
  const MaterialDesc& m = s.materials[0];
  EXPECT_EQ(m.diffuse, Color(0.8, 0.4, 0.2));
  EXPECT_EQ(m.specular, Color(0.3, 0.3, 0.3));
  EXPECT_EQ(m.shininess, 20);
  EXPECT_EQ(m.transmission, Color(0.4, 0.4, 0.4));
  EXPECT_EQ(m.ior, 1.5);
  EXPECT_EQ(m.ambient, Color(0, 0, 0));
  EXPECT_EQ(m.emissive, Color(0, 0, 0));
  EXPECT_TRUE(m.hasReflection());
  ASSERT_EQ(s.spheres.size(), 2u);
  EXPECT_EQ(s.spheres[0].material, -1);  // before any 'f': the default material
  EXPECT_EQ(s.spheres[1].material, 0);
  EXPECT_EQ(s.spheres[1].center, Vec3(1, 1, 1));
  EXPECT_EQ(s.spheres[1].radius, 2);
}

TEST(NffReader, PolygonsBecomeTriangles) {
  const SceneDesc s = parse("p 3\n0 0 0\n1 0 0\n0 1 0\np 4\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n");
  ASSERT_EQ(s.triangles.size(), 3u);
  EXPECT_EQ(s.triangles[0].v[1].position, Vec3(1, 0, 0));
  EXPECT_EQ(s.triangles[0].v[0].normal, Vec3(0, 0, 0));  // flat: the face normal is used
  EXPECT_FALSE(s.triangles[0].hasUv);
  double area = 0;
  for (int i = 1; i < 3; ++i) {
    const auto& t = s.triangles[i];
    const Vec3 n = cross(t.v[1].position - t.v[0].position, t.v[2].position - t.v[0].position);
    EXPECT_GT(n.z, 0);  // wound like the polygon
    area += length(n) / 2;
  }
  EXPECT_DOUBLE_EQ(area, 1.0);
}

TEST(NffReader, PatchesKeepUnitVertexNormals) {
  const SceneDesc s = parse("pp 3\n0 0 0 0 0 2\n1 0 0 0 3 0\n0 1 0 1 1 0\n");
  ASSERT_EQ(s.triangles.size(), 1u);
  EXPECT_EQ(s.triangles[0].v[0].normal, Vec3(0, 0, 1));
  EXPECT_EQ(s.triangles[0].v[1].normal, Vec3(0, 1, 0));
  EXPECT_NEAR(length(s.triangles[0].v[2].normal), 1, 1e-15);
}

TEST(NffReader, CommentsAndLineBreaksCarryNoMeaning) {
  const SceneDesc s = parse("# a comment\ns 0 0 0\n  1 # trailing\n\tc 0 0 0 1\n0 0 2 1\n#\n");
  EXPECT_EQ(s.spheres.size(), 1u);
  EXPECT_EQ(s.triangles.size(), std::size_t(2 * NffReadOptions{}.coneSegments));
}

TEST(NffReader, ZeroSegmentsGivesExactOpenConesWithTheirMaterial) {
  NffReadOptions options;
  options.coneSegments = 0;
  const SceneDesc s = readNffText(
      "f 1 0 0 1 0 0 0 0\nc 1 2 3 0.5 4 5 6 0.25\nf 0 1 0 1 0 0 0 0\nc 0 0 0 1 0 0 1 0\n"
      "c 0 0 0 1 0 0 0 1\n",  // zero height: skipped as the facets are
      "cones.nff", options);
  EXPECT_TRUE(s.triangles.empty());
  ASSERT_EQ(s.cones.size(), 2u);
  EXPECT_EQ(s.cones[0].base, Vec3(1, 2, 3));
  EXPECT_EQ(s.cones[0].baseRadius, 0.5);
  EXPECT_EQ(s.cones[0].apex, Vec3(4, 5, 6));
  EXPECT_EQ(s.cones[0].apexRadius, 0.25);
  EXPECT_EQ(s.cones[1].apexRadius, 0);
  EXPECT_NE(s.cones[0].material, s.cones[1].material);
  EXPECT_EQ(s.materials[std::size_t(s.cones[1].material)].diffuse, Color(0, 1, 0));
  // Through loadScene, the option is LoadOptions::nffConeSegments.
  EXPECT_EQ(readNffText("c 1 2 3 0.5 4 5 6 0.25\n", "one.nff").cones.size(), 0u);
}

TEST(NffReader, CylinderIsRoundWithOutwardSmoothNormals) {
  NffReadOptions options;
  options.coneSegments = 32;
  const SceneDesc s = readNffText("c 1 1 0 0.5 1 1 3 0.5\n", "cyl.nff", options);
  ASSERT_EQ(s.triangles.size(), 64u);
  for (const TriangleDesc& t : s.triangles) {
    const Vec3 g = cross(t.v[1].position - t.v[0].position, t.v[2].position - t.v[0].position);
    for (const VertexDesc& v : t.v) {
      const Vec3 radial = v.position - Vec3(1, 1, v.position.z);
      EXPECT_NEAR(length(radial), 0.5, 1e-12);
      EXPECT_NEAR(v.normal.z, 0, 1e-12);
      EXPECT_NEAR(dot(v.normal, radial / 0.5), 1, 1e-12);
      EXPECT_GT(dot(g, v.normal), 0);  // facets wind outward
    }
  }
}

TEST(NffReader, ConeNormalsTiltWithTheSlopeAndTipsCloseUp) {
  NffReadOptions options;
  options.coneSegments = 16;
  const SceneDesc s = readNffText("c 0 0 0 1 0 0 1 0\n", "cone.nff", options);
  ASSERT_EQ(s.triangles.size(), 16u);  // the pointed end needs one triangle per facet
  for (const TriangleDesc& t : s.triangles) {
    EXPECT_EQ(t.v[2].position, Vec3(0, 0, 1));
    // A cone of slope 45°: every normal leans up by 45°.
    for (const VertexDesc& v : t.v) EXPECT_NEAR(v.normal.z, std::sqrt(0.5), 1e-12);
  }
}

double polygonArea(const std::vector<Vec3>& poly) { return length(newellNormal(poly)) / 2; }

// Crossing-number test in the xy plane.
bool insideXy(const std::vector<Vec3>& poly, double x, double y) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec3 &a = poly[i], &b = poly[j];
    if ((a.y > y) != (b.y > y) && x < (b.x - a.x) * (y - a.y) / (b.y - a.y) + a.x) inside = !inside;
  }
  return inside;
}

// A gear-like outline: 36 teeth, alternating radii, so half the corners are reflex.
std::vector<Vec3> gearOutline(int teeth) {
  std::vector<Vec3> poly;
  for (int i = 0; i < teeth * 4; ++i) {
    const double a = 2 * std::numbers::pi * i / (teeth * 4);
    const double r = (i / 2) % 2 == 0 ? 1.0 : 0.8;
    poly.push_back(Vec3(r * std::cos(a), r * std::sin(a), 0.25));
  }
  return poly;
}

TEST(EarClipping, ConcaveGearKeepsAreaCountAndStaysInside) {
  const std::vector<Vec3> poly = gearOutline(36);
  const auto tris = triangulatePolygon(poly);
  ASSERT_EQ(tris.size(), poly.size() - 2);
  double area = 0;
  for (const auto& t : tris) {
    const Vec3 &a = poly[t[0]], &b = poly[t[1]], &c = poly[t[2]];
    const Vec3 n = cross(b - a, c - a);
    EXPECT_GT(n.z, 0);  // wound like the polygon (counter-clockwise)
    area += n.z / 2;
    const Vec3 centroid = (a + b + c) / 3;
    EXPECT_TRUE(insideXy(poly, centroid.x, centroid.y)) << t[0] << " " << t[1] << " " << t[2];
  }
  EXPECT_NEAR(area, polygonArea(poly), 1e-12);
}

TEST(EarClipping, ClockwiseTiltedPolygonKeepsItsWinding) {
  // The comb, reversed and tilted out of every axis plane.
  std::vector<Vec3> poly = {{0, 0, 0}, {4, 0, 0}, {4, 3, 0}, {3, 3, 0}, {3, 1, 0},
                            {2, 1, 0}, {2, 3, 0}, {1, 3, 0}, {1, 1, 0}, {0, 1, 0}};
  std::reverse(poly.begin(), poly.end());
  for (Vec3& p : poly) p = Vec3(p.x, 0.6 * p.y - 0.8 * p.z, 0.8 * p.y + 0.6 * p.z + 0.3 * p.x);
  const Vec3 normal = newellNormal(poly);
  const auto tris = triangulatePolygon(poly);
  ASSERT_EQ(tris.size(), poly.size() - 2);
  double area = 0;
  for (const auto& t : tris) {
    const Vec3 n = cross(poly[t[1]] - poly[t[0]], poly[t[2]] - poly[t[0]]);
    EXPECT_GT(dot(n, normal), 0);
    area += length(n) / 2;
  }
  EXPECT_NEAR(area, polygonArea(poly), 1e-12);
}

TEST(EarClipping, CollinearAndRepeatedVerticesAddNoSlivers) {
  // A square with a vertex in the middle of each side and one corner repeated.
  const std::vector<Vec3> poly = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 0, 0}, {2, 1, 0},
                                  {2, 2, 0}, {1, 2, 0}, {0, 2, 0}, {0, 1, 0}};
  const auto tris = triangulatePolygon(poly);
  double area = 0;
  for (const auto& t : tris) {
    const double a = length(cross(poly[t[1]] - poly[t[0]], poly[t[2]] - poly[t[0]])) / 2;
    EXPECT_GT(a, 1e-9);
    area += a;
  }
  EXPECT_NEAR(area, 4, 1e-12);
  EXPECT_EQ(tris.size(), 6u);  // 8 distinct vertices
}

TEST(EarClipping, DegeneratePolygonGivesNothing) {
  const std::vector<Vec3> line = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  EXPECT_TRUE(triangulatePolygon(line).empty());
}

TEST(NffReader, ConcavePolygonThroughTheReader) {
  std::string text = "p 144\n";
  for (const Vec3& p : gearOutline(36)) text += std::to_string(p.x) + " " + std::to_string(p.y) + " 0.25\n";
  EXPECT_EQ(parse(text).triangles.size(), 142u);
}

TEST(NffReaderErrors, MalformedNumberIsLocated) {
  const std::string e = errorOf("b 0 0 0\ns 0 0 0 1\ns 1 x2 0 1\n");
  EXPECT_NE(e.find("test.nff:3:5: error:"), std::string::npos) << e;
  EXPECT_NE(e.find("sphere centre"), std::string::npos) << e;
  EXPECT_NE(e.find("'x2'"), std::string::npos) << e;
  EXPECT_NE(e.find("s 1 x2 0 1"), std::string::npos) << e;  // the offending line is quoted
}

TEST(NffReaderErrors, MissingPolygonCount) {
  const std::string e = errorOf("p\n0 0 0\n");
  EXPECT_NE(e.find("test.nff:2:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("vertex count"), std::string::npos) << e;
}

TEST(NffReaderErrors, TooSmallPolygonCount) {
  EXPECT_NE(errorOf("p 2\n0 0 0\n1 1 1\n").find("test.nff:1:3:"), std::string::npos);
}

TEST(NffReaderErrors, TruncatedPolygon) {
  const std::string e = errorOf("p 4\n0 0 0\n1 0 0\n1 1 0\n");
  EXPECT_NE(e.find("unexpected end of file: the polygon has 3 of its 4 vertices"), std::string::npos) << e;
  EXPECT_NE(e.find("test.nff:5:1:"), std::string::npos) << e;  // the end of the file
}

TEST(NffReaderErrors, PolygonCutShortByTheNextCommand) {
  const std::string e = errorOf("p 4\n0 0 0\n1 0 0\n1 1 0\ns 0 0 0 1\n");
  EXPECT_NE(e.find("test.nff:5:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 4 vertices, found 3"), std::string::npos) << e;
}

TEST(NffReaderErrors, UnknownCommand) {
  const std::string e = errorOf("s 0 0 0 1\n  tpp 3\n");
  EXPECT_NE(e.find("test.nff:2:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown NFF command 'tpp'"), std::string::npos) << e;
}

TEST(NffReaderErrors, ViewBlockOrder) {
  const std::string e = errorOf("v\nfrom 0 0 0\nup 0 1 0\n");
  EXPECT_NE(e.find("test.nff:3:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 'at'"), std::string::npos) << e;
}

TEST(NffReaderErrors, BadValues) {
  EXPECT_NE(errorOf("s 0 0 0 -1\n").find("radius"), std::string::npos);
  EXPECT_NE(errorOf("f 1 1 1 1 0 10 0\n").find("unexpected end of file"), std::string::npos);
  EXPECT_NE(errorOf("v\nfrom 0 0 0\nat 0 0 1\nup 0 1 0\nangle 190\n").find("test.nff:5:7:"), std::string::npos);
  EXPECT_NE(errorOf("v\nfrom 0 0 0\nat 0 0 1\nup 0 0 2\nangle 40\nhither 1\nresolution 5 5\n").find("test.nff:4:1:"),
            std::string::npos);
  EXPECT_NE(errorOf("v\nfrom 0 0 0\nat 0 0 1\nup 0 1 0\nangle 40\nhither 1\nresolution 0 5\n").find("image width"),
            std::string::npos);
}

class NffFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    m_dir = fs::temp_directory_path() /
            ("raygrid_nff_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(m_dir);
    fs::create_directories(m_dir);
  }
  void TearDown() override { fs::remove_all(m_dir); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = m_dir / name;
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path m_dir;
};

TEST_F(NffFiles, ReadsPlainAndXzFilesThroughLoadScene) {
  const std::string text = "b 1 0 0\nl 0 0 5\ns 0 0 0 1\np 3\n0 0 0\n1 0 0\n0 1 0\n";
  const std::string plain = write("it's.nff", text);  // a quote in the name tests the shell quoting
  const SceneDesc a = loadScene(plain);
  EXPECT_EQ(a.spheres.size(), 1u);
  EXPECT_EQ(a.triangles.size(), 1u);
  const std::string cmd = "xz -k -f \"" + plain + "\"";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const SceneDesc b = loadScene(plain + ".xz");
  EXPECT_EQ(b.spheres.size(), 1u);
  EXPECT_EQ(b.background, Color(1, 0, 0));
  EXPECT_EQ(b.sourcePath, plain + ".xz");
}

TEST_F(NffFiles, ErrorsFarIntoALargeFileKeepLineAndText) {
  // Several read chunks of input, so tokens and the quoted line straddle buffer refills.
  std::string text;
  const int count = 150000;
  for (int i = 0; i < count; ++i) text += "s " + std::to_string(i) + " 0.5 -0.25 1\n";
  text += "s 1 2 3 oops\n";
  const std::string path = write("large.nff", text);
  try {
    readNffFile(path);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(e.where().line, count + 1);
    EXPECT_EQ(e.where().column, 9);
    EXPECT_NE(std::string(e.what()).find("\n  s 1 2 3 oops"), std::string::npos) << e.what();
  }
  text.resize(text.size() - 13);
  const SceneDesc s = readNffFile(write("large_ok.nff", text));
  ASSERT_EQ(s.spheres.size(), std::size_t(count));
  EXPECT_EQ(s.spheres.back().center, Vec3(count - 1, 0.5, -0.25));
}

TEST(NffReader, NumberSpellingsAndCrLf) {
  const SceneDesc s = parse("s +1 1e-1 -.5 2E0\r\nb 1. 0 0\r\n");
  ASSERT_EQ(s.spheres.size(), 1u);
  EXPECT_EQ(s.spheres[0].center, Vec3(1, 0.1, -0.5));
  EXPECT_EQ(s.spheres[0].radius, 2);
  EXPECT_EQ(s.background, Color(1, 0, 0));
  EXPECT_NE(errorOf("s 0 0 0 nan\n").find("test.nff:1:9:"), std::string::npos);
  EXPECT_NE(errorOf("s 0 0 0 1,5\n").find("'1,5'"), std::string::npos);
}

TEST_F(NffFiles, ErrorsInsideXzNameTheArchive) {
  const std::string plain = write("bad.nff", "s 0 0 0 1\ns 0 0 zero 1\n");
  ASSERT_EQ(std::system(("xz -f \"" + plain + "\"").c_str()), 0);
  try {
    loadScene(plain + ".xz");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.nff.xz:2:7:"), std::string::npos) << e.what();
  }
}

TEST_F(NffFiles, CorruptArchiveBlamesXz) {
  const std::string path = write("corrupt.nff.xz", "this is not xz data");
  try {
    loadScene(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot decompress"), std::string::npos) << e.what();
  }
}

TEST_F(NffFiles, LoadSceneDispatchesByExtensionWhateverTheCase) {
  EXPECT_EQ(loadScene(write("UPPER.NFF", "s 0 0 0 1\n")).spheres.size(), 1u);
  EXPECT_EQ(loadScene(write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")).triangles.size(), 1u);
  // A .ray file goes to the .ray reader: NFF text there is not valid .ray.
  EXPECT_THROW(loadScene(write("not.ray", "s 0 0 0 1\n")), std::runtime_error);
  EXPECT_THROW(loadScene(m_dir.string()), std::runtime_error);  // a directory
}

TEST_F(NffFiles, MissingFileAndUnknownExtension) {
  try {
    loadScene((m_dir / "nope.nff").string());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nope.nff': no such file"), std::string::npos) << e.what();
  }
  const std::string other = write("scene.dae", "x");
  try {
    loadScene(other);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(".ray, .nff, .nff.xz, .obj"), std::string::npos) << e.what();
  }
}

// The SPD files in /work/shared/scenes/spd with the counts of its README. Cones add
// 2 · coneSegments triangles each (none of the SPD cones comes to a point).
struct SpdCase {
  const char* file;
  std::size_t spheres, polygonTriangles, cones, lights;
};

const SpdCase kSpdSmall[] = {
    {"balls_size3.nff", 820, 2, 0, 3},         {"balls_size4.nff", 7381, 2, 0, 3},
    {"balls_size5.nff.xz", 66430, 2, 0, 3},    {"gears_size4.nff.xz", 0, 36610, 0, 5},
    {"mount_size6.nff", 4, 8192, 0, 1},        {"rings_size7.nff", 4200, 2, 4200, 3},
    {"tree_size11.nff", 4095, 2, 4095, 7},     {"teapot_size6.nff", 0, 2328, 0, 2},
    {"teapot_size12.nff.xz", 0, 9408, 0, 2},   {"teapot_size25.nff.xz", 0, 41050, 0, 2},
    {"teapot_size50.nff.xz", 0, 164600, 0, 2}, {"tetra_size6.nff", 0, 4096, 0, 1},
    {"tetra_size7.nff", 0, 16384, 0, 1},       {"tetra_size8.nff.xz", 0, 65536, 0, 1},
};
const SpdCase kSpdLarge[] = {
    {"balls_size6.nff.xz", 597871, 2, 0, 3},
    {"teapot_size125.nff.xz", 0, 1030250, 0, 2},
    {"tetra_size10.nff.xz", 0, 1048576, 0, 1},
};

void checkSpd(const SpdCase& c) {
  const fs::path path = fs::path(RAYGRID_SHARED_SCENES) / "spd" / c.file;
  if (!fs::exists(path)) GTEST_SKIP() << path << " is absent";
  const auto start = std::chrono::steady_clock::now();
  const SceneDesc s = loadScene(path.string());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("  %-24s %8zu triangles %7zu spheres  %.2f s\n", c.file, s.triangles.size(), s.spheres.size(), seconds);
  const std::size_t coneTriangles = c.cones * 2 * std::size_t(NffReadOptions{}.coneSegments);
  EXPECT_EQ(s.spheres.size(), c.spheres) << c.file;
  EXPECT_EQ(s.triangles.size(), c.polygonTriangles + coneTriangles) << c.file;
  EXPECT_EQ(s.lights.size(), c.lights) << c.file;
  EXPECT_TRUE(s.hasCamera) << c.file;
  EXPECT_EQ(s.imageWidth, 512) << c.file;
  EXPECT_TRUE(s.warnings.empty()) << c.file << ": " << (s.warnings.empty() ? "" : s.warnings.front());
  for (const LightDesc& l : s.lights) EXPECT_DOUBLE_EQ(l.diffuse.x, 1 / std::sqrt(double(c.lights))) << c.file;
}

TEST(SpdScenes, LoadWithReadmeCounts) {
  if (!fs::exists(fs::path(RAYGRID_SHARED_SCENES) / "spd")) GTEST_SKIP() << "no shared scenes";
  for (const SpdCase& c : kSpdSmall) checkSpd(c);
}

// The three million-primitive files, apart so that they can be filtered out when in a hurry.
TEST(SpdScenesLarge, LoadWithReadmeCounts) {
  if (!fs::exists(fs::path(RAYGRID_SHARED_SCENES) / "spd")) GTEST_SKIP() << "no shared scenes";
  for (const SpdCase& c : kSpdLarge) checkSpd(c);
}

// The SPD's gear faces are the concave polygons that matter: each must give n − 2 triangles
// that keep the polygon's winding, lie inside it and add up to its area.
TEST(SpdScenes, GearFacesAreEarClippedExactly) {
  const fs::path path = fs::path(RAYGRID_SHARED_SCENES) / "spd" / "gears_size4.nff.xz";
  if (!fs::exists(path)) GTEST_SKIP() << path << " is absent";
  std::FILE* pipe = ::popen(("xz -dc '" + path.string() + "'").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string text;
  char buf[65536];
  for (std::size_t got; (got = std::fread(buf, 1, sizeof buf, pipe)) > 0;) text.append(buf, got);
  ASSERT_EQ(::pclose(pipe), 0);

  std::istringstream in(text);
  int faces = 0;
  for (std::string word; in >> word;) {
    if (word != "p") continue;
    int n = 0;
    in >> n;
    std::vector<Vec3> poly(n);
    for (Vec3& v : poly) in >> v.x >> v.y >> v.z;
    if (n < 100) continue;
    ++faces;
    const Vec3 normal = newellNormal(poly);
    const auto tris = triangulatePolygon(poly);
    ASSERT_EQ(tris.size(), std::size_t(n - 2)) << "face " << faces;
    // Gear faces lie in planes z = const, so the xy crossing test applies.
    ASSERT_GT(std::abs(normal.z), 0.999 * length(normal));
    double area = 0;
    for (const auto& t : tris) {
      const Vec3 &a = poly[t[0]], &b = poly[t[1]], &c = poly[t[2]];
      const Vec3 g = cross(b - a, c - a);
      ASSERT_GT(dot(g, normal), 0) << "face " << faces;
      area += length(g) / 2;
      const Vec3 centroid = (a + b + c) / 3;
      ASSERT_TRUE(insideXy(poly, centroid.x, centroid.y)) << "face " << faces;
    }
    EXPECT_NEAR(area, length(normal) / 2, 1e-9 * area) << "face " << faces;
  }
  EXPECT_EQ(faces, 128);
}

TEST(SpdScenes, BallsCameraAndMaterials) {
  const fs::path path = fs::path(RAYGRID_SHARED_SCENES) / "spd" / "balls_size3.nff";
  if (!fs::exists(path)) GTEST_SKIP() << path << " is absent";
  const SceneDesc s = loadScene(path.string());
  EXPECT_EQ(s.camera.eye, Vec3(2.1, 1.3, 1.7));
  EXPECT_DOUBLE_EQ(s.camera.halfAngle, 22.5 * std::numbers::pi / 180);
  EXPECT_EQ(s.background, Color(0.078, 0.361, 0.753));
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[1].diffuse, Color(0.5, 0.45, 0.35));
  EXPECT_EQ(s.materials[1].specular, Color(0.5, 0.5, 0.5));
  EXPECT_EQ(s.materials[1].shininess, 3.0827);
  EXPECT_EQ(s.triangles[0].material, 0);
  EXPECT_EQ(s.spheres[0].material, 1);
}

}  // namespace
}  // namespace raygrid
