// An unknown .ray command is an error at its line naming the nearest known command, since a
// typo would silently drop its object; --lenient (RayReadOptions::lenient) makes it a warning.
#include <gtest/gtest.h>

#include <filesystem>

#include "ray_test_support.h"
#include "raygrid/io/ray_reader.h"

namespace raygrid {
namespace {

using testing::hasWarning;
using testing::readError;
using testing::ScratchDir;

constexpr const char* kTypo =
    "#material 0 0 0  0 0 0  1 0 0  0 0 0  1  0 0 0  1  -1 !red!\n"
    "#shape_sphre 0  0 0 0  1\n"
    "#shape_sphere 0  3 0 0  1\n";

TEST(RayUnknownCommand, IsAnErrorAtItsLineWithTheNearestCommand) {
  ScratchDir dir;
  const std::string path = dir.write("typo.ray", kTypo);
  const std::string msg = readError(path);
  EXPECT_NE(msg.find(path + ":2:1: error: #shape_sphre: unknown command; did you mean #shape_sphere?"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("--lenient"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\n  #shape_sphre 0  0 0 0  1\n"), std::string::npos) << msg;
}

TEST(RayUnknownCommand, NothingNearMeansNoGuess) {
  ScratchDir dir;
  const std::string msg = readError(dir.write("far.ray", "#frobnicate 1 2 3\n#shape_sphere -1 0 0 0 1\n"));
  EXPECT_NE(msg.find("#frobnicate: unknown command"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("did you mean"), std::string::npos) << msg;
}

TEST(RayUnknownCommand, InAnIncludedFileTheChainIsNamed) {
  ScratchDir dir;
  dir.write("leaf.ray", "#vertex_nmu 3\n");
  const std::string msg = readError(dir.write("top.ray", "#ray_file leaf.ray\n"));
  EXPECT_NE(msg.find("leaf.ray:1:1: error: #vertex_nmu: unknown command; did you mean #vertex_num?"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("top.ray:1:1: note: included from here"), std::string::npos) << msg;
}

TEST(RayUnknownCommand, LenientSkipsItWithAWarningAndTheSuggestion) {
  ScratchDir dir;
  const std::string path = dir.write("typo.ray", kTypo);
  RayReadOptions lenient;
  lenient.lenient = true;
  const SceneDesc s = readRayFile(path, lenient);
  EXPECT_EQ(s.spheres.size(), 1u);
  EXPECT_TRUE(hasWarning(s, path + ":2:1: warning: #shape_sphre: unknown command, skipped with its 5 arguments; did "
                                   "you mean #shape_sphere?"))
      << ::testing::PrintToString(s.warnings);
}

TEST(RayUnknownCommand, EveryCommandOfThePublicScenesIsKnown) {
  // Strict reading is the default: every real course file must still load without --lenient.
  const auto dir = testing::publicScenesDir();
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << "no " << dir;
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.path().extension() != ".ray") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    SceneDesc s;
    EXPECT_NO_THROW(s = readRayFile(entry.path().string()));
    EXPECT_FALSE(hasWarning(s, "unknown command"));
  }
  EXPECT_GE(files, 5);
}

}  // namespace
}  // namespace raygrid
