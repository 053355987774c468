// Frame sequences: camera paths read from `#camera` lines, numbered output names, and
// `raygrid render --camera-path` writing one frame per camera, each the image of that camera.
#include "raygrid/io/camera_path.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "raygrid/io/image_io.h"
#include "raygrid/io/scene_error.h"

using namespace raygrid;
namespace fs = std::filesystem;

namespace {

fs::path scratch() {
  const fs::path d = fs::temp_directory_path() / ("raygrid_camera_path_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

std::string write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p.string();
}

TEST(CameraPath, ReadsTheViewersCameraLinesInTheScenesConvention) {
  const std::string path = write(scratch() / "a.txt",
                                 "// recorded\n#camera 1 2 3  0 0 -2  0 1 0  1.2\n\n"
                                 "#camera 0 0 0  1 0 0  0 1 0  0.6  0.1 4\n");
  const auto jhu = readCameraPath(path, Dialect::Jhu);
  ASSERT_EQ(jhu.size(), 2u);
  EXPECT_EQ(jhu[0].eye, Vec3(1, 2, 3));
  EXPECT_EQ(jhu[0].dir, Vec3(0, 0, -1));
  EXPECT_DOUBLE_EQ(jhu[0].halfAngle, 0.6);
  EXPECT_DOUBLE_EQ(jhu[1].lensRadius, 0.1);
  EXPECT_DOUBLE_EQ(jhu[1].focusDistance, 4);
  EXPECT_DOUBLE_EQ(readCameraPath(path, Dialect::Princeton)[0].halfAngle, 1.2);
}

TEST(CameraPath, ErrorsNameTheFileAndLine) {
  const std::string path = write(scratch() / "b.txt", "#camera 1 2 3  0 0 -1  0 1 0  0.6\n#camera 1 2 x\n");
  try {
    readCameraPath(path, Dialect::Jhu);
    FAIL() << "accepted a malformed camera";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("b.txt:2: error: expected a number, found 'x'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(readCameraPath(write(scratch() / "c.txt", "// nothing\n"), Dialect::Jhu), SceneError);
}

TEST(CameraPath, FrameNamesTakeOnePrintfNumber) {
  EXPECT_EQ(framePath("frames/%04d.png", 7), "frames/0007.png");
  EXPECT_EQ(framePath("f%d.png", 12), "f12.png");
  EXPECT_THROW(framePath("out.png", 1), std::invalid_argument);
  EXPECT_THROW(framePath("%d-%d.png", 1), std::invalid_argument);
  EXPECT_THROW(framePath("%s.png", 1), std::invalid_argument);
}

int run(const std::string& cmd) {
  const int status = std::system((cmd + " 2>/dev/null").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string bytes(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

TEST(CameraPath, RenderWritesEveryFrameAsItsCameraAloneWould) {
  const fs::path d = scratch() / "render";
  fs::create_directories(d);
  const std::string scene = std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray";
  const std::string path = write(d / "path.txt",
                                 "#camera 0.2 3.5 11  0 -0.25 -1  0 1 0  0.6\n"
                                 "#camera 4 3 9  -0.4 -0.25 -1  0 1 0  0.6\n");
  const std::string base = std::string(RAYGRID_BINARY) + " render " + scene + " --res 24x16 --spp 2 -q ";
  ASSERT_EQ(run(base + "--camera-path " + path + " -o " + (d / "f%03d.png").string()), 0);
  ASSERT_TRUE(fs::exists(d / "f000.png"));
  ASSERT_TRUE(fs::exists(d / "f001.png"));
  EXPECT_FALSE(fs::exists(d / "f002.png"));
  // The first camera is the scene's own, written alike: the same bytes as a plain render.
  ASSERT_EQ(run(base + "-o " + (d / "single.png").string()), 0);
  EXPECT_EQ(bytes((d / "f000.png").string()), bytes((d / "single.png").string()));
  EXPECT_NE(bytes((d / "f000.png").string()), bytes((d / "f001.png").string()));
  // One progress report over both frames: its total is every frame's samples, reached once.
  const std::string log = (d / "progress.txt").string();
  ASSERT_EQ(std::system((std::string(RAYGRID_BINARY) + " render " + scene + " --res 24x16 --spp 2 --camera-path " +
                         path + " -o " + (d / "g%d.png").string() + " 2> " + log)
                            .c_str()),
            0);
  const std::string progress = bytes(log);
  EXPECT_NE(progress.find("of 1536 samples"), std::string::npos) << progress;  // 2 x 24 x 16 x 2
  EXPECT_EQ(progress.find("of 768 samples"), std::string::npos) << progress;
  EXPECT_EQ(progress.find("100%"), progress.rfind("100%")) << progress;
  // Without a frame number in the name nothing is rendered.
  EXPECT_NE(run(base + "--camera-path " + path + " -o " + (d / "same.png").string()), 0);
  EXPECT_FALSE(fs::exists(d / "same.png"));
  fs::remove_all(d);
}

// --stats over a camera path counts every frame's rays, not the last frame's alone.
TEST(CameraPath, StatsSumTheRaysOfEveryFrame) {
  const fs::path d = scratch() / "stats";
  fs::create_directories(d);
  const std::string scene = std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray";
  const std::string path = write(d / "path.txt",
                                 "#camera 0.2 3.5 11  0 -0.25 -1  0 1 0  0.6\n"
                                 "#camera 4 3 9  -0.4 -0.25 -1  0 1 0  0.6\n"
                                 "#camera 0.2 3.5 11  0 -0.25 -1  0 1 0  0.6\n");
  const std::string log = (d / "stats.txt").string();
  ASSERT_EQ(
      std::system((std::string(RAYGRID_BINARY) + " render " + scene + " --res 24x16 --spp 2 -q --stats --camera-path " +
                   path + " -o " + (d / "f%d.png").string() + " 2> " + log)
                      .c_str()),
      0);
  const std::string stats = bytes(log);
  EXPECT_NE(stats.find("summed over the 3 frames"), std::string::npos) << stats;
  EXPECT_NE(stats.find("rays eye 2304 "), std::string::npos) << stats;  // 3 x 24 x 16 x 2
  fs::remove_all(d);
}

}  // namespace
