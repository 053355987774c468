// Every error the .ray reader reports: located at file:line:col, naming the command and what it
// expected, with the offending line; and no crash on truncated, empty or garbage input.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "ray_test_support.h"
#include "raygrid/io/ray_reader.h"

namespace raygrid {
namespace {

using testing::readError;
using testing::ScratchDir;

// Reads text as scene.ray and checks that the error's first line is located at
// "scene.ray:line:col: error: " and says message.
void expectError(const std::string& text, const std::string& where, const std::string& message) {
  ScratchDir dir;
  const std::string path = dir.write("scene.ray", text);
  const std::string msg = readError(path);
  const std::string first = msg.substr(0, msg.find('\n'));
  EXPECT_EQ(first.rfind(path + ":" + where + ": error: ", 0), 0u) << "wanted " << where << "\ngot: " << msg;
  EXPECT_NE(first.find(message), std::string::npos) << "wanted: " << message << "\ngot: " << msg;
}

const std::string kVertices8 = [] {
  std::string s;
  for (int i = 0; i < 8; ++i) s += "#vertex " + std::to_string(i) + " 0 0  0 0 1  0 0\n";
  return s;
}();

TEST(RayErrors, WrongArgumentCount) {
  expectError("#shape_sphere 0 1 2\n#shape_sphere -1 0 0 0 1\n", "1:1",
              "#shape_sphere: expected 5 numbers (m cx cy cz r), got 3");
  expectError("#camera 0 0 0 0 0 -1 0 1 0\n", "1:1", "#camera: expected 10 numbers");
  expectError("#vertex 1 2 3\n", "1:1", "#vertex: expected 8 numbers (px py pz nx ny nz s t), got 3");
  expectError("#light_point 1 1 1 0 0 0 1 0\n", "1:1", "#light_point: expected 9 numbers");
  expectError("#shape_cylinder -1 0 0 0 1\n", "1:1", "#shape_cylinder: expected 6 numbers (m cx cy cz r h) or 9");
  expectError("#material 1 2 3 !x!\n", "1:1", "#material: expected 16 numbers (Princeton");
  expectError("#group_begin 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0\n#group_end\n", "1:1", "#group_begin: expected 16 numbers");
  expectError("#texture\n#shape_sphere -1 0 0 0 1\n", "1:1", "#texture: expected 1 file name, got 0 words");
}

TEST(RayErrors, TruncatedFileSaysWhereItEnds) {
  expectError("#shape_sphere -1 0 0 0 1\n#shape_triangle 0\n 1 2", "2:1",
              "#shape_triangle: expected 4 numbers (m i j k), got 3 (the file ends here)");
}

TEST(RayErrors, MalformedAndNonFiniteNumbersPointAtTheToken) {
  expectError("#shape_sphere -1 0 1.2.3 0 1\n", "1:20", "#shape_sphere: malformed number '1.2.3'");
  expectError("#shape_sphere -1 0 0 0 abc\n", "1:24", "#shape_sphere: malformed number 'abc'");
  expectError("#background 0.5\n  nan 0\n", "2:3", "#background: non-finite number 'nan'");
  expectError("#ambient inf 0 0\n", "1:10", "#ambient: non-finite number 'inf'");
  expectError("#shape_sphere -1 0 0 0 1e999\n", "1:24", "#shape_sphere: number '1e999' is out of range");
  expectError("#shape_triangle 0.5 0 0 0\n", "1:17", "#shape_triangle: material index must be an integer");
}

TEST(RayErrors, IndicesOutOfRange) {
  // The example of docs/ray-format.md: line 12 holds the triangle after 8 vertices and a material.
  const std::string scene = kVertices8 + "#material 0 0 0 0 0 0 1 1 1 0 0 0 1 0 0 0 1 -1 !!\n// two\n// three\n" +
                            "#shape_triangle 0 1 2 9\n";
  expectError(scene, "12:1", "#shape_triangle: vertex index 9 out of range (8 vertices defined)");
  expectError(kVertices8 + "#shape_triangle -1 0 -1 2\n", "9:1", "vertex index -1 out of range");
  expectError("#shape_sphere 2 0 0 0 1\n", "1:1", "#shape_sphere: material index 2 out of range (0 materials defined");
  expectError("#shape_sphere -2 0 0 0 1\n", "1:1", "material index -2 out of range");
  expectError("#material 0 0 0 0 0 0 1 1 1 0 0 0 1 0 0 0 1 3 !!\n", "1:1",
              "#material: texture index 3 out of range (0 textures defined");
  expectError("#ray_file_instance 0\n", "1:1",
              "#ray_file_instance: ray file index 0 out of range (0 ray files defined)");
}

TEST(RayErrors, NegativeSizes) {
  expectError("#shape_sphere -1 0 0 0 -1\n", "1:1", "#shape_sphere: negative radius -1");
  expectError("#shape_cylinder -1 0 0 0 -2 1\n", "1:1", "#shape_cylinder: negative radius -2");
  expectError("#shape_cone -1 0 0 0 1 -1\n", "1:1", "#shape_cone: negative height -1");
  expectError("#shape_box -1 0 0 0 1 -1 1\n", "1:1", "#shape_box: negative side length");
  expectError("#light_point 1 1 1 0 0 0 1 0 0 -0.5\n", "1:1", "#light_point: negative radius -0.5");
  expectError("#material 0 0 0 0 0 0 1 1 1 0 0 0 1 0 0 0 1 -1 !! -0.1\n", "1:1", "#material: negative gloss");
}

TEST(RayErrors, GroupsMustBeInvertibleAndBalanced) {
  expectError("#group_begin 1 0 0 0  0 0 0 0  0 0 1 0  0 0 0 1\n#group_end\n", "1:1", "#group_begin: singular matrix");
  expectError("#shape_sphere -1 0 0 0 1\n#group_end\n", "2:1", "#group_end: no open group to close");
  expectError("#group_begin 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n#group_end 3\n", "2:12",
              "#group_end: expected no arguments, found '3'");
}

TEST(RayErrors, BadGeometry) {
  expectError("#camera 0 0 0  0 0 0  0 1 0  1\n", "1:1", "#camera: the view direction is zero");
  expectError("#camera 0 0 0  0 1 0  0 2 0  1\n", "1:1", "#camera: the up vector is parallel");
  expectError("#camera 0 0 0  0 0 -1  0 1 0  -1\n", "1:1", "#camera: the angle ha must be positive");
  expectError("#camera 0 0 0  0 0 -1  0 1 0  60\n", "1:1", "#camera: the angle ha = 60 is too wide");
  expectError("#light_dir 1 1 1 0 0 0\n", "1:1", "#light_dir: the direction is zero");
  expectError("#shape_plane -1 0 0 0 0 0 0\n", "1:1", "#shape_plane: the normal is zero");
  expectError("#light_point 1 1 1 0 0 0 -1 0 0\n", "1:1",
              "#light_point: attenuation coefficients must not be negative");
}

TEST(RayErrors, MissingFiles) {
  expectError("// textures\n#texture nowhere.bmp\n", "2:1", "#texture: cannot open texture 'nowhere.bmp'");
  expectError("#ray_file sub/none.ray\n", "1:1", "#ray_file: cannot open 'sub/none.ray'");
  const std::string msg = readError("/nonexistent/dir/scene.ray");
  EXPECT_NE(msg.find("/nonexistent/dir/scene.ray: error: cannot open"), std::string::npos) << msg;
}

TEST(RayErrors, UnreadableTextureNamesTheReason) {
  ScratchDir dir;
  dir.write("broken.png", "not really a png");
  const std::string msg = readError(dir.write("scene.ray", "#texture broken.png\n"));
  EXPECT_NE(msg.find("#texture: cannot load texture 'broken.png'"), std::string::npos) << msg;
}

TEST(RayErrors, OtherFormatsWithTheSameExtensionAreNamed) {
  expectError("SBT-raytracer 1.0\ncamera { position = (0,0,0); }\n", "1:1", "SBT-raytracer scene");
  expectError("/* rayshade */\neyep 0 0 5\nlookp 0 0 0\n", "2:1", "Rayshade scene ('eyep'");
  expectError("#include \"defs.h\"\neyep 0 0 5\n", "2:1", "Rayshade scene");
  expectError("v\nfrom 0 0 5\nat 0 0 0\n", "2:1", "looks like an NFF scene");
  expectError("hello world\n", "1:1", "expected a #command such as #camera or #shape_sphere, found 'hello'");
}

TEST(RayErrors, MessageShowsTheOffendingLineAndACaret) {
  ScratchDir dir;
  const std::string msg = readError(dir.write("scene.ray", "#shape_sphere -1 0 0 0 x7\n"));
  EXPECT_NE(msg.find("\n  #shape_sphere -1 0 0 0 x7\n"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\n" + std::string(25, ' ') + "^"), std::string::npos) << msg;
}

TEST(RayErrors, BinaryGarbageIsRejected) {
  ScratchDir dir;
  std::string bytes(512, '\0');
  std::mt19937 rng(7);
  for (char& c : bytes) c = char(rng() & 0xff);
  bytes[3] = '\0';
  const std::string msg = readError(dir.write("garbage.ray", bytes));
  EXPECT_NE(msg.find("binary data"), std::string::npos) << msg;
}

// Any prefix of a valid scene and any mangled byte must give a scene or a SceneError: never
// another exception, a crash or undefined behaviour (run under sanitizers to see the last).
TEST(RayErrors, TruncatedAndMangledInputNeverCrashes) {
  std::ifstream in(testing::rayDataDir() / "princeton.ray", std::ios::binary);
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  ASSERT_GT(text.size(), 200u);
  ScratchDir dir;
  std::mt19937 rng(42);
  int rejected = 0, accepted = 0;
  const char alphabet[] =
      "#0123456789.-+e !/\n\t\x01\xff"
      "abcxyz";
  for (int round = 0; round < 400; ++round) {
    std::string t = text.substr(0, rng() % (text.size() + 1));
    if (round % 2 == 1 && !t.empty())
      for (int k = 0; k < 3; ++k) t[rng() % t.size()] = alphabet[rng() % (sizeof alphabet - 1)];
    const std::string path = dir.write("fuzz.ray", t);
    try {
      readRayFile(path);
      ++accepted;
    } catch (const SceneError&) {
      ++rejected;
    } catch (const std::exception& e) {
      FAIL() << "non-SceneError exception: " << e.what() << "\ninput:\n" << t;
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_GT(accepted, 0);
}

}  // namespace
}  // namespace raygrid
