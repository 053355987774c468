// Whole-or-nothing output files: the temporary file is created exclusively under a random name, so
// a symlink planted where the old predictable name was is never followed.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

#include "ray_test_support.h"
#include "raygrid/io/atomic_file.h"

namespace raygrid::testing {
namespace {

std::string contents(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(AtomicFile, APlantedSymlinkIsNotFollowed) {
  ScratchDir dir;
  const std::string victim = dir.write("victim.txt", "keep me");
  const fs::path out = dir.path() / "out.png";
  // The names the writer once used: <out>.tmp.<pid>.<n>.
  for (int n = 0; n < 4; ++n)
    fs::create_symlink(victim, out.string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(n));
  writeFileAtomically(out.string(), "new bytes", "test file");
  EXPECT_EQ(contents(victim), "keep me");
  EXPECT_EQ(contents(out), "new bytes");
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) entries += !e.is_symlink();
  EXPECT_EQ(entries, 2u);  // victim and out: no temporary file left
}

TEST(AtomicFile, TheOutputGetsTheUsualPermissions) {
  ScratchDir dir;
  const mode_t old = ::umask(022);
  const fs::path out = dir.path() / "o.ppm";
  writeFileAtomically(out.string(), "x", "test file");
  ::umask(old);
  struct stat st {};
  ASSERT_EQ(::stat(out.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
}

TEST(AtomicFile, AMissingFolderIsAnErrorNamingIt) {
  try {
    writeFileAtomically("/nonexistent_folder_raygrid/x.png", "x", "image 'x.png'");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("image 'x.png': cannot create a temporary file"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace raygrid::testing
