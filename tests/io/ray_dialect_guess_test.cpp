// A top file without #material takes the dialect of the first file of its tree that shows one,
// and its camera's angle is read in that dialect; when no file shows it, the guess is said.
#include <gtest/gtest.h>

#include "ray_test_support.h"
#include "raygrid/io/ray_reader.h"

namespace raygrid {
namespace {

using testing::hasWarning;
using testing::readError;
using testing::ScratchDir;

constexpr const char* kPrincetonMaterial = "#material 0.1 0.1 0.1  0.8 0 0  0 0 0  0 0 0  0.5 0 1 -1 !red!\n";
constexpr const char* kJhuMaterial = "#material 0 0 0  0.1 0.1 0.1  0 0.8 0  0 0 0  10  0 0 0  1  -1 !green!\n";

TEST(RayDialectGuess, TopFileTakesTheDialectOfItsFirstIncludedFileThatShowsOne) {
  ScratchDir dir;
  dir.write("bare.ray", "#shape_sphere -1 5 0 0 1\n");  // shows nothing
  dir.write("parts.ray", std::string(kPrincetonMaterial) + "#shape_sphere 0 0 0 0 1\n");
  dir.write("later.ray", std::string(kJhuMaterial) + "#shape_sphere 0 2 0 0 1\n");
  const std::string top = dir.write("top.ray",
                                    "#camera 0 0 5  0 0 -1  0 1 0  0.4\n"
                                    "#ray_file bare.ray\n#ray_file parts.ray\n#ray_file later.ray\n"
                                    "#ray_file_instance 0\n#ray_file_instance 1\n#ray_file_instance 2\n");
  const SceneDesc s = readRayFile(top);
  EXPECT_EQ(s.dialect, Dialect::Princeton);
  EXPECT_DOUBLE_EQ(s.camera.halfAngle, 0.4);  // Princeton: ha is the half angle
  EXPECT_NE(s.dialectNote.find("dialect: princeton (detected from the 16-number #material at"), std::string::npos)
      << s.dialectNote;
  EXPECT_NE(s.dialectNote.find("parts.ray:1, the first file that shows it"), std::string::npos) << s.dialectNote;
  EXPECT_FALSE(hasWarning(s, "by guess")) << ::testing::PrintToString(s.warnings);
  // Each included file still reads its own materials by its own dialect.
  EXPECT_FALSE(hasWarning(s, "layout in a file read as")) << ::testing::PrintToString(s.warnings);
}

TEST(RayDialectGuess, CameraAngleReadUnderAGuessIsWarnedAbout) {
  ScratchDir dir;
  const std::string path = dir.write("bare.ray", "#camera 0 0 5  0 0 -1  0 1 0  1.0\n#shape_sphere -1 0 0 0 1\n");
  const SceneDesc s = readRayFile(path);
  EXPECT_EQ(s.dialect, Dialect::Jhu);
  EXPECT_DOUBLE_EQ(s.camera.halfAngle, 0.5);
  EXPECT_TRUE(hasWarning(s, path + ":1:1: warning: #camera: the angle ha was read as the full vertical angle (jhu) by "
                                   "guess"))
      << ::testing::PrintToString(s.warnings);
  // Forced, or shown by the file itself: no guess, no warning.
  EXPECT_FALSE(hasWarning(readRayFile(path, RayReadOptions{Dialect::Jhu}), "by guess"));
  const std::string shown = dir.write("shown.ray", std::string("#camera 0 0 5  0 0 -1  0 1 0  1.0\n") + kJhuMaterial);
  EXPECT_FALSE(hasWarning(readRayFile(shown), "by guess"));
}

TEST(RayDialectGuess, AnAngleTooWideForTheDialectFoundLaterIsStillAnError) {
  ScratchDir dir;
  dir.write("parts.ray", kPrincetonMaterial);
  // 2.0 is a fine full angle but no half angle: once parts.ray shows Princeton, it is refused.
  const std::string msg = readError(dir.write("top.ray", "#camera 0 0 5  0 0 -1  0 1 0  2.0\n#ray_file parts.ray\n"));
  EXPECT_NE(msg.find("top.ray:1:1: error: #camera: the angle ha = 2 is too wide: the princeton dialect"),
            std::string::npos)
      << msg;
}

}  // namespace
}  // namespace raygrid
