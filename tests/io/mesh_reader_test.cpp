// PLY, glTF and STL meshes through readMeshFile, and meshes placed by a .ray scene's #ray_file.
#include "raygrid/io/mesh_reader.h"

#include <gtest/gtest.h>

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "ray_test_support.h"
#include "raygrid/io/obj_reader.h"
#include "raygrid/io/scene_loader.h"

namespace raygrid {
namespace {

using testing::ScratchDir;
namespace fs = std::filesystem;

std::string readError(const std::string& path) {
  try {
    loadScene(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected " << path << " to be rejected";
  return {};
}

// A unit square in z = 0 as two quads' worth of vertices: 0 (0,0) 1 (1,0) 2 (1,1) 3 (0,1) and a
// fifth vertex (2,1), with one quad face and one triangle face.
const char* kAsciiHeader =
    "ply\nformat ascii 1.0\ncomment raygrid test\nelement vertex 5\nproperty float x\nproperty float y\n"
    "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n";
const char* kAsciiBody = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 1 0\n4 0 1 2 3\n3 1 4 2\n";

template <typename T>
void put(std::string& out, T value, bool bigEndian) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if (bigEndian) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

std::string binaryPly(bool bigEndian) {
  std::string s = std::string("ply\nformat ") + (bigEndian ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\nelement face 2\n"
                  "property list uchar int vertex_indices\nend_header\n";
  const float v[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 1, 0}};
  for (const auto& p : v)
    for (float c : p) put(s, c, bigEndian);
  put<std::uint8_t>(s, 4, bigEndian);
  for (std::int32_t i : {0, 1, 2, 3}) put(s, i, bigEndian);
  put<std::uint8_t>(s, 3, bigEndian);
  for (std::int32_t i : {1, 4, 2}) put(s, i, bigEndian);
  return s;
}

void expectSquareAndTriangle(const SceneDesc& scene) {
  ASSERT_EQ(scene.triangles.size(), 3u);  // the quad fanned into two, and the triangle
  EXPECT_EQ(scene.triangles[0].v[0].position, Vec3(0, 0, 0));
  EXPECT_EQ(scene.triangles[0].v[1].position, Vec3(1, 0, 0));
  EXPECT_EQ(scene.triangles[0].v[2].position, Vec3(1, 1, 0));
  EXPECT_EQ(scene.triangles[1].v[2].position, Vec3(0, 1, 0));
  EXPECT_EQ(scene.triangles[2].v[1].position, Vec3(2, 1, 0));
  for (const TriangleDesc& t : scene.triangles) EXPECT_EQ(t.material, -1);
}

TEST(PlyReader, AsciiFacesAreFannedInFileOrder) {
  ScratchDir dir;
  expectSquareAndTriangle(loadScene(dir.write("m.ply", std::string(kAsciiHeader) + kAsciiBody)));
}

TEST(PlyReader, BinaryLittleAndBigEndianReadAsAscii) {
  ScratchDir dir;
  expectSquareAndTriangle(loadScene(dir.write("le.ply", binaryPly(false))));
  expectSquareAndTriangle(loadScene(dir.write("be.ply", binaryPly(true))));
}

TEST(PlyReader, TriangleStripsKeepOneWindingAndRestartAtMinusOne) {
  ScratchDir dir;
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 7\nproperty float x\nproperty float y\nproperty float z\n"
      "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
      "0 0 0\n0 1 0\n1 0 0\n1 1 0\n2 0 0\n5 5 0\n6 5 0\n"
      "9 0 1 2 3 4 -1 5 2 6\n";
  const SceneDesc scene = loadScene(dir.write("s.ply", ply));
  ASSERT_EQ(scene.triangles.size(), 4u);  // three from the first strip, one from the second
  for (std::size_t i = 0; i < 3; ++i) {
    const TriangleDesc& t = scene.triangles[i];
    const Vec3 n = cross(t.v[1].position - t.v[0].position, t.v[2].position - t.v[0].position);
    EXPECT_LT(n.z, 0) << "triangle " << i << " of the strip is flipped";
  }
  EXPECT_EQ(scene.triangles[2].v[2].position, Vec3(2, 0, 0));
  EXPECT_EQ(scene.triangles[3].v[0].position, Vec3(5, 5, 0));
  EXPECT_EQ(scene.triangles[3].v[2].position, Vec3(6, 5, 0));
}

TEST(PlyReader, ErrorsNameTheFileAndTheLine) {
  ScratchDir dir;
  const std::string outOfRange = readError(
      dir.write("a.ply", std::string(kAsciiHeader) + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 1 0\n4 0 1 2 3\n3 1 9 2\n"));
  EXPECT_NE(outOfRange.find("a.ply:17: error: vertex index 9 out of range (the file has 5 vertices"), std::string::npos)
      << outOfRange;
  const std::string badNumber = readError(dir.write("b.ply", std::string(kAsciiHeader) + "0 0 0\n1 x 0\n"));
  EXPECT_NE(badNumber.find("b.ply:12: error: expected y (a number), found 'x'"), std::string::npos) << badNumber;
  const std::string truncated = readError(dir.write("c.ply", std::string(kAsciiHeader) + "0 0 0\n1 0 0\n"));
  EXPECT_NE(truncated.find("c.ply:12: error: the file ends after 2 of 5 'vertex' elements"), std::string::npos)
      << truncated;
  std::string cut = binaryPly(false);
  cut.resize(cut.size() - 5);
  const std::string binary = readError(dir.write("d.ply", cut));
  EXPECT_NE(binary.find("d.ply: error: the file ends inside its data (truncated)"), std::string::npos) << binary;
  const std::string header =
      readError(dir.write("e.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quux x\n"));
  EXPECT_NE(header.find("e.ply:4: error: unknown property type 'quux'"), std::string::npos) << header;
}

// One triangle in an external buffer, under a node translated by (10, 0, 0), with a red material.
std::string gltfTriangle() {
  return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
"nodes":[{"mesh":0,"translation":[10,0,0]}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0},"material":0}]}],
"materials":[{"name":"red","pbrMetallicRoughness":{"baseColorFactor":[0.8,0.1,0.1,1]}}],
"buffers":[{"uri":"tri.bin","byteLength":36}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36}],
"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}]})";
}

std::string gltfBuffer() {
  std::string b;
  for (float c : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(b, c, false);
  return b;
}

TEST(GltfReader, NodeTransformsAndBaseColourApply) {
  ScratchDir dir;
  dir.write("tri.bin", gltfBuffer());
  const SceneDesc scene = loadScene(dir.write("tri.gltf", gltfTriangle()));
  ASSERT_EQ(scene.triangles.size(), 1u);
  EXPECT_EQ(scene.triangles[0].v[0].position, Vec3(10, 0, 0));
  EXPECT_EQ(scene.triangles[0].v[2].position, Vec3(10, 1, 0));
  const int m = scene.triangles[0].material;
  ASSERT_GE(m, 0);
  EXPECT_EQ(scene.materials[std::size_t(m)].name, "red");
  EXPECT_NEAR(scene.materials[std::size_t(m)].diffuse.x, 0.8, 1e-6);
  EXPECT_NEAR(scene.materials[std::size_t(m)].diffuse.y, 0.1, 1e-6);
}

TEST(GltfReader, AMissingBufferNamesTheFile) {
  ScratchDir dir;
  const std::string e = readError(dir.write("tri.gltf", gltfTriangle()));
  EXPECT_NE(e.find("tri.gltf: error: cannot read the mesh"), std::string::npos) << e;
}

TEST(RayMeshFile, PlacedByTheGroupWithTheMaterialOverride) {
  ScratchDir dir;
  dir.write("m.ply", std::string(kAsciiHeader) + kAsciiBody);
  dir.write("tri.bin", gltfBuffer());
  dir.write("tri.gltf", gltfTriangle());
  const std::string scene = dir.write("s.ray",
                                      "#material 0 0 0  0 0 0  0 0.5 0  0 0 0  1 0 0 0  1 -1 !green!\n"
                                      "#ray_file m.ply 0\n#ray_file tri.gltf\n"
                                      "#group_begin 2 0 0 1  0 2 0 0  0 0 2 0  0 0 0 1\n"
                                      "#ray_file_instance 0\n#ray_file_instance 1\n#group_end\n");
  const SceneDesc desc = loadScene(scene);
  ASSERT_EQ(desc.triangles.size(), 4u);
  EXPECT_EQ(desc.triangles[0].v[0].position, Vec3(1, 0, 0));  // (0,0,0) scaled by 2, moved by 1
  EXPECT_EQ(desc.triangles[2].v[1].position, Vec3(5, 2, 0));  // (2,1,0)
  for (int i = 0; i < 3; ++i) EXPECT_EQ(desc.materials[std::size_t(desc.triangles[i].material)].name, "green");
  EXPECT_EQ(desc.triangles[3].v[0].position, Vec3(21, 0, 0));  // the glTF node's (10,0,0), scaled, moved
  EXPECT_EQ(desc.materials[std::size_t(desc.triangles[3].material)].name, "red");
}

TEST(RayMeshFile, ErrorsSayWhichSceneNamedTheMesh) {
  ScratchDir dir;
  dir.write("m.ply", std::string(kAsciiHeader) + "0 0 0\n");
  const std::string e = readError(dir.write("s.ray", "#ray_file m.ply\n"));
  EXPECT_NE(e.find("m.ply:11: error: the file ends after 1 of 5 'vertex' elements"), std::string::npos) << e;
  EXPECT_NE(e.find("s.ray:1:1: note: included from here"), std::string::npos) << e;
  const std::string m = readError(dir.write("t.ray", "#ray_file m.ply 3\n"));
  EXPECT_NE(m.find("t.ray:1:17: error: #ray_file: material index 3 out of range (0 materials defined"),
            std::string::npos)
      << m;
}

// The real meshes, converted by assimp's exporter (as `assimp export` would) to PLY and glTF:
// the same triangles come back as from the OBJ.
TEST(MeshReaderRealFiles, SpotAsPlyAndGlbMatchesTheObj) {
  const fs::path xz = fs::path(RAYGRID_SHARED_SCENES) / "meshes" / "spot" / "spot_triangulated.obj.xz";
  if (!fs::exists(xz)) GTEST_SKIP() << xz << " is absent";
  ScratchDir dir;
  const std::string obj = (dir.path() / "spot.obj").string();
  ASSERT_EQ(std::system(("xz -dc '" + xz.string() + "' > '" + obj + "'").c_str()), 0);
  const SceneDesc reference = readObjFile(obj);
  Assimp::Importer importer;
  const aiScene* ai = importer.ReadFile(obj, aiProcess_Triangulate);
  ASSERT_NE(ai, nullptr);
  Assimp::Exporter exporter;
  for (const auto& [format, name] : {std::pair{"plyb", "spot.ply"}, std::pair{"glb2", "spot.glb"}}) {
    const std::string path = (dir.path() / name).string();
    ASSERT_EQ(exporter.Export(ai, format, path), AI_SUCCESS) << exporter.GetErrorString();
    const SceneDesc mesh = readMeshFile(path);
    ASSERT_EQ(mesh.triangles.size(), reference.triangles.size()) << name;
    double worst = 0;
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        worst = std::max(worst, length(mesh.triangles[i].v[k].position - reference.triangles[i].v[k].position));
        if (mesh.triangles[i].hasUv)
          worst = std::max(worst, std::abs(mesh.triangles[i].v[k].uv.y - reference.triangles[i].v[k].uv.y));
      }
    EXPECT_LT(worst, 1e-6) << name;
  }
}

}  // namespace
}  // namespace raygrid
