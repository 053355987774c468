// OBJ reading: a cube with normals, texture coordinates and a .mtl with a map_Kd texture, all
// written by the test; concave faces, missing materials and located errors.
#include "raygrid/io/obj_reader.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "raygrid/io/image_io.h"
#include "raygrid/io/scene_error.h"
#include "raygrid/io/scene_loader.h"

namespace raygrid {
namespace {

namespace fs = std::filesystem;

class ObjReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    m_dir = fs::temp_directory_path() /
            ("raygrid_obj_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(m_dir);
    fs::create_directories(m_dir);
  }
  void TearDown() override { fs::remove_all(m_dir); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = m_dir / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path m_dir;
};

// A unit cube: 8 positions, 6 normals, 4 texture coordinates, two materials, quads.
const char* kCubeObj = R"(# cube
mtllib cube.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
vn 0 0 -1
vn 0 0 1
vn 0 -1 0
vn 0 1 0
vn -1 0 0
vn 1 0 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
usemtl painted
f 1/1/1 4/4/1 3/3/1 2/2/1
f 5/1/2 6/2/2 7/3/2 8/4/2
usemtl glass
f 1/1/3 2/2/3 6/3/3 5/4/3
f 4/1/4 8/2/4 7/3/4 3/4/4
f 1//5 5//5 8//5 4//5
f 2 3 7 6
)";

const char* kCubeMtl = R"(newmtl painted
Ka 0.1 0.2 0.3
Kd 0.8 0.6 0.4
Ks 0.5 0.5 0.5
Ke 0.01 0.02 0.03
Ns 40
map_Kd textures/checker.png

newmtl glass
Kd 0.1 0.1 0.1
d 0.25
Ni 1.5
illum 7
)";

TEST_F(ObjReaderTest, CubeWithNormalsUvsAndMaterials) {
  Image checker(2, 2, Color(1, 1, 1));
  checker.at(0, 0) = Color(0, 0, 0);
  fs::create_directories(m_dir / "textures");
  saveImage(checker, (m_dir / "textures" / "checker.png").string());
  write("cube.mtl", kCubeMtl);
  const std::string path = write("cube.obj", kCubeObj);

  const SceneDesc s = loadScene(path);
  EXPECT_FALSE(s.hasCamera);
  EXPECT_TRUE(s.lights.empty());
  EXPECT_EQ(s.sourcePath, path);
  ASSERT_EQ(s.triangles.size(), 12u);
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();

  ASSERT_EQ(s.materials.size(), 2u);
  const MaterialDesc& painted = s.materials[0];
  EXPECT_EQ(painted.name, "painted");
  EXPECT_NEAR(painted.ambient.y, 0.2, 1e-6);
  EXPECT_NEAR(painted.diffuse.x, 0.8, 1e-6);
  EXPECT_NEAR(painted.specular.z, 0.5, 1e-6);
  EXPECT_NEAR(painted.emissive.z, 0.03, 1e-6);
  EXPECT_EQ(painted.shininess, 40);
  EXPECT_EQ(painted.transmission, Color(0, 0, 0));
  EXPECT_FALSE(painted.specularReflects);  // no illum 3: Ks is only a highlight
  ASSERT_EQ(painted.texture, 0);
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].image.width, 2);
  EXPECT_EQ(s.textures[0].image.at(0, 0), Color(0, 0, 0));
  EXPECT_NE(s.textures[0].path.find("checker.png"), std::string::npos);

  const MaterialDesc& glass = s.materials[1];
  EXPECT_NEAR(glass.transmission.x, 0.75, 1e-6);
  EXPECT_NEAR(glass.ior, 1.5, 1e-6);
  EXPECT_EQ(glass.texture, -1);
  EXPECT_TRUE(glass.specularReflects);

  // Faces 0-1 painted, 2-5 glass; every quad splits into two triangles.
  for (int i = 0; i < 12; ++i) EXPECT_EQ(s.triangles[i].material, i < 4 ? 0 : 1) << i;

  double area = 0;
  for (const TriangleDesc& t : s.triangles) {
    const Vec3 g = cross(t.v[1].position - t.v[0].position, t.v[2].position - t.v[0].position);
    area += length(g) / 2;
  }
  EXPECT_NEAR(area, 6, 1e-12);

  // The bottom face: normal (0,0,-1), texture coordinates present.
  const TriangleDesc& bottom = s.triangles[0];
  EXPECT_TRUE(bottom.hasUv);
  for (const VertexDesc& v : bottom.v) {
    EXPECT_EQ(v.normal, Vec3(0, 0, -1));
    EXPECT_EQ(v.position.z, 0);
    EXPECT_EQ(v.uv, (Vec2{v.position.x, v.position.y}));  // as the vt lines pair them
  }

  // f 1//5 ...: normals without texture coordinates.
  EXPECT_FALSE(s.triangles[8].hasUv);
  EXPECT_EQ(s.triangles[8].v[0].normal, Vec3(-1, 0, 0));
  // f 2 3 7 6: neither; the face normal is used.
  EXPECT_FALSE(s.triangles[10].hasUv);
  EXPECT_EQ(s.triangles[10].v[0].normal, Vec3(0, 0, 0));
}

TEST_F(ObjReaderTest, ConcaveFaceIsEarClipped) {
  // An L shape of area 3: a fan from the first vertex would cover area outside it.
  const std::string path = write("l.obj", "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nf 3 4 5 6 1 2\n");
  const SceneDesc s = readObjFile(path);
  ASSERT_EQ(s.triangles.size(), 4u);
  double area = 0;
  for (const TriangleDesc& t : s.triangles) {
    const Vec3 g = cross(t.v[1].position - t.v[0].position, t.v[2].position - t.v[0].position);
    EXPECT_GT(g.z, 0);
    area += g.z / 2;
  }
  EXPECT_NEAR(area, 3, 1e-12);
}

TEST_F(ObjReaderTest, NegativeIndicesAndNoMaterials) {
  const std::string path = write("n.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n");
  const SceneDesc s = readObjFile(path);
  ASSERT_EQ(s.triangles.size(), 1u);
  EXPECT_EQ(s.triangles[0].material, -1);
  EXPECT_EQ(s.triangles[0].v[1].position, Vec3(1, 0, 0));
  EXPECT_TRUE(s.materials.empty());
}

TEST_F(ObjReaderTest, MissingMtlAndTextureAreWarnings) {
  write("t.mtl", "newmtl m\nKd 1 0 0\nmap_Kd nowhere.png\n");
  const std::string path =
      write("t.obj", "mtllib t.mtl\nmtllib absent.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
  const SceneDesc s = readObjFile(path);
  ASSERT_EQ(s.triangles.size(), 1u);
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].texture, -1);
  bool textureWarning = false;
  for (const std::string& w : s.warnings) textureWarning |= w.find("nowhere.png") != std::string::npos;
  EXPECT_TRUE(textureWarning);
}

TEST_F(ObjReaderTest, TexturesResolveAgainstAnMtlInASubfolder) {
  fs::create_directories(m_dir / "materials" / "maps");
  saveImage(Image(1, 1, Color(0, 1, 0)), (m_dir / "materials" / "maps" / "green.ppm").string());
  write("materials/m.mtl", "newmtl m\nKd 1 1 1\nmap_Kd maps\\green.ppm\n");  // a Windows-style name
  const std::string path = write("s.obj", "mtllib materials/m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
  const SceneDesc s = readObjFile(path);
  ASSERT_EQ(s.materials.size(), 1u);
  ASSERT_EQ(s.materials[0].texture, 0);
  EXPECT_EQ(s.textures[0].image.at(0, 0), Color(0, 1, 0));
}

// A scene that includes meshes shares one texture budget with them: the reader takes the texels
// from the budget it is given, and refuses a texture that does not fit in what is left.
TEST_F(ObjReaderTest, TexturesTakeTheirTexelsFromTheBudgetGiven) {
  saveImage(Image(8, 8, Color(0, 1, 0)), (m_dir / "green.ppm").string());
  write("m.mtl", "newmtl m\nKd 1 1 1\nmap_Kd green.ppm\n");
  const std::string path = write("s.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
  std::uint64_t budget = 1 << 20;
  const SceneDesc s = readObjFile(path, &budget);
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_LT(budget, std::uint64_t(1) << 20);
  EXPECT_GE(budget, (std::uint64_t(1) << 20) - 8 * 8 * 16);
  std::uint64_t small = 8;
  EXPECT_THROW(readObjFile(path, &small), std::runtime_error);
  EXPECT_EQ(small, 8u);
}

TEST_F(ObjReaderTest, BadFaceIndexIsLocated) {
  const std::string path = write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 0\n");
  try {
    readObjFile(path);
    FAIL() << "expected an error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.where().file, path);
    EXPECT_EQ(e.where().line, 5) << e.what();
  }
}

// tinyobjloader checks no index range: each kind of index past what the file defines, and a
// relative one before the first, is an error at its face's line (the faces with fewer than three
// corners that tinyobjloader drops, and a group switch, must not throw the count off).
TEST_F(ObjReaderTest, IndexOutOfRangeIsLocatedAtItsFace) {
  const std::string head = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1 2\ng part\nf 1/1/1 2/1/1 3/1/1\n";
  const struct {
    const char* face;
    const char* expected;
  } cases[] = {{"f 1 2 4", "vertex 4"},
               {"f 1/2 2/1 3/1", "texture coordinate 2"},
               {"f 1//1 2//1 3//2", "normal 2"},
               {"f -1 -2 -4", "a vertex before the first"}};
  for (const auto& c : cases) {
    const std::string path = write("range.obj", head + "# a comment\n" + c.face + "\n");
    try {
      readObjFile(path);
      ADD_FAILURE() << c.face << ": expected an error";
    } catch (const SceneError& e) {
      EXPECT_EQ(e.where().file, path);
      EXPECT_EQ(e.where().line, 10) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
    }
  }
}

TEST_F(ObjReaderTest, MissingFileNamesIt) {
  try {
    readObjFile((m_dir / "absent.obj").string());
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("absent.obj"), std::string::npos);
  }
}

// The public meshes come as .obj.xz: liblzma in process gives the reader the same text, so the
// same triangles, materials and error locations.
TEST_F(ObjReaderTest, XzCompressedObjReadsAsThePlainFile) {
  const std::string obj = write("quad.obj",
                                "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                "usemtl red\nf 1/1 2/2 3/3 4/4\n");
  write("quad.mtl", "newmtl red\nKd 0.8 0.1 0.1\n");
  ASSERT_EQ(std::system(("xz -k -f '" + obj + "'").c_str()), 0);
  const SceneDesc plain = loadScene(obj);
  const SceneDesc packed = loadScene(obj + ".xz");
  ASSERT_EQ(packed.triangles.size(), 2u);
  ASSERT_EQ(packed.triangles.size(), plain.triangles.size());
  for (std::size_t i = 0; i < plain.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(packed.triangles[i].v[k].position, plain.triangles[i].v[k].position);
      EXPECT_EQ(packed.triangles[i].v[k].uv, plain.triangles[i].v[k].uv);
    }
  ASSERT_EQ(packed.materials.size(), plain.materials.size());
  EXPECT_EQ(packed.materials.back().diffuse, plain.materials.back().diffuse);
  EXPECT_EQ(packed.materials.back().name, "red");

  const std::string bad = write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
  ASSERT_EQ(std::system(("xz -f '" + bad + "'").c_str()), 0);
  try {
    loadScene(bad + ".xz");
    FAIL() << "expected an error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.where().line, 5) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.obj.xz"), std::string::npos) << e.what();
  }
}

TEST_F(ObjReaderTest, CorruptXzIsAnErrorNamingTheFile) {
  const std::string path = write("broken.obj.xz",
                                 "\xfd"
                                 "7zXZ this is not an archive");
  try {
    loadScene(path);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.obj.xz"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("liblzma"), std::string::npos) << e.what();
  }
}

TEST(ObjReaderRealMeshes, PublicXzMeshesLoadAsPublished) {
  const fs::path meshes = fs::path(RAYGRID_SHARED_SCENES) / "meshes";
  if (!fs::exists(meshes)) GTEST_SKIP() << meshes << " is absent";
  // Triangle counts as the meshes' README gives them.
  const SceneDesc spot = loadScene((meshes / "spot" / "spot_triangulated.obj.xz").string());
  EXPECT_EQ(spot.triangles.size(), 5856u);
  for (const TriangleDesc& t : spot.triangles) ASSERT_TRUE(t.hasUv);
  EXPECT_EQ(loadScene((meshes / "stanford-bunny.obj.xz").string()).triangles.size(), 69451u);
}

}  // namespace
}  // namespace raygrid
