// The raygrid command end to end: images written atomically, errors that write nothing,
// determinism across runs and thread counts, depth AOV against brute force, Ctrl-C.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include "raygrid/accel/world.h"
#include "raygrid/io/image_io.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/render/camera.h"

namespace fs = std::filesystem;
using namespace raygrid;

namespace {

const std::string kBinary = RAYGRID_BINARY;
const std::string kDefaultScene = std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray";

fs::path tempDir() {
  const fs::path d = fs::temp_directory_path() / ("raygrid_cli_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

// Runs a shell command, returns its exit status.
int run(const std::string& cmd) {
  const int status = std::system((cmd + " 2>/tmp/raygrid_cli_stderr_" + std::to_string(getpid())).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string lastStderr() {
  std::ifstream f("/tmp/raygrid_cli_stderr_" + std::to_string(getpid()));
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string readBytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(RenderCommand, RendersTheDefaultSceneToPng) {
  const fs::path out = tempDir() / "default.png";
  ASSERT_EQ(run(kBinary + " render " + kDefaultScene + " --res 64x48 --spp 2 -q -o " + out.string()), 0)
      << lastStderr();
  const Image img = loadImage(out.string());
  EXPECT_EQ(img.width, 64);
  EXPECT_EQ(img.height, 48);
  double sum = 0;
  for (const auto& p : img.pixels) sum += p.x + p.y + p.z;
  EXPECT_GT(sum / img.pixels.size(), 0.1);  // lit, not black
}

TEST(RenderCommand, SceneErrorExitsNonZeroAndLeavesTheOutputUntouched) {
  const fs::path dir = tempDir();
  const fs::path scene = dir / "bad.ray";
  std::ofstream(scene) << "#camera 0 0 5  0 0 -1  0 1 0  0.5\n#vertex 0 0 0 0 0 0 0 0\n#shape_triangle -1 0 0 7\n";
  const fs::path out = dir / "keep.png";
  std::ofstream(out) << "previous contents";
  EXPECT_NE(run(kBinary + " render " + scene.string() + " -o " + out.string()), 0);
  const std::string err = lastStderr();
  EXPECT_NE(err.find("bad.ray:3:"), std::string::npos) << err;
  EXPECT_NE(err.find("out of range"), std::string::npos) << err;
  EXPECT_EQ(readBytes(out), "previous contents");
  // No temporary file is left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir))
    files += e.path().filename().string().find("keep.png") != std::string::npos;
  EXPECT_EQ(files, 1);
}

TEST(RenderCommand, UnknownOutputExtensionFailsClearly) {
  const fs::path out = tempDir() / "x.gif";
  EXPECT_NE(run(kBinary + " render " + kDefaultScene + " --res 8 --spp 1 -q -o " + out.string()), 0);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(lastStderr().find("gif"), std::string::npos) << lastStderr();
}

TEST(RenderCommand, SameSeedGivesTheSameBytesForAnyThreadCount) {
  const fs::path dir = tempDir();
  const std::string base = kBinary + " render " + kDefaultScene + " --res 48x36 --spp 4 --seed 3 -q";
  ASSERT_EQ(run(base + " --threads 1 -o " + (dir / "t1.pfm").string()), 0);
  ASSERT_EQ(run(base + " --threads 2 -o " + (dir / "t2.pfm").string()), 0);
  ASSERT_EQ(run(base + " --threads 0 -o " + (dir / "t0.pfm").string()), 0);
  const std::string a = readBytes(dir / "t1.pfm");
  EXPECT_GT(a.size(), 48u * 36u * 12u);
  EXPECT_EQ(a, readBytes(dir / "t2.pfm"));
  EXPECT_EQ(a, readBytes(dir / "t0.pfm"));
}

TEST(RenderCommand, ExrOutputHoldsTheValuesOfThePfm) {
  const fs::path dir = tempDir();
  const std::string base = kBinary + " render " + kDefaultScene + " --res 40x30 --spp 2 --seed 5 -q -o ";
  ASSERT_EQ(run(base + (dir / "v.pfm").string()), 0) << lastStderr();
  ASSERT_EQ(run(base + (dir / "v.exr").string()), 0) << lastStderr();
  const Image pfm = loadPfm((dir / "v.pfm").string()), exr = loadImage((dir / "v.exr").string());
  ASSERT_EQ(exr.width, 40);
  ASSERT_EQ(exr.height, 30);
  EXPECT_EQ(exr.pixels, pfm.pixels);  // both linear float: the same values bit for bit
}

TEST(RenderCommand, DepthAovMatchesBruteForceOnEveryPixel) {
  const fs::path out = tempDir() / "depth.pfm";
  ASSERT_EQ(run(kBinary + " render " + kDefaultScene + " --res 80x60 --aov depth -q -o " + out.string()), 0)
      << lastStderr();
  const Image depth = loadPfm(out.string());
  const SceneDesc desc = loadScene(kDefaultScene);
  const World world = World::build(desc);
  const Camera cam(desc.camera, 80, 60);
  int hits = 0;
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x) {
      const auto h = world.intersectBruteForce(cam.pixelCentreRay(x, y), kInfinity);
      const float got = float(depth.at(x, y).x);
      if (!h) {
        EXPECT_TRUE(std::isinf(got)) << x << "," << y;
        continue;
      }
      ++hits;
      EXPECT_EQ(got, float(h->t)) << x << "," << y;  // PFM stores float: compare at float precision
    }
  EXPECT_GT(hits, 80 * 60 / 2);
}

TEST(RenderCommand, InterruptWritesThePartialImageAndExitsNonZero) {
  const fs::path out = tempDir() / "partial.png";
  fs::remove(out);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(kBinary.c_str(), kBinary.c_str(), "render", kDefaultScene.c_str(), "--res", "400x300", "--spp", "4096", "-q",
          "-o", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  ASSERT_TRUE(fs::exists(out));
  const Image img = loadImage(out.string());
  EXPECT_EQ(img.width, 400);
}

TEST(RenderCommand, EveryPublicSceneRenders) {
  const fs::path dir = fs::path(RAYGRID_SHARED_SCENES) / "public";
  if (!fs::exists(dir)) GTEST_SKIP() << "no shared scenes at " << dir;
  int count = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".ray") continue;
    const fs::path out = tempDir() / (e.path().stem().string() + ".png");
    EXPECT_EQ(run(kBinary + " render " + e.path().string() + " --res 64x48 --spp 2 -q -o " + out.string()), 0)
        << e.path() << ": " << lastStderr();
    EXPECT_TRUE(fs::exists(out)) << e.path();
    ++count;
  }
  EXPECT_GE(count, 5);
}

}  // namespace

namespace {

// An OBJ has no lights. Rendered as it is, it would be black but for the ambient term; render
// lights it by default and says so, and --no-default-light leaves it as written.
TEST(RenderCommand, SceneWithoutLightsGetsADefaultLightUnlessAskedNot) {
  const fs::path dir = tempDir();
  const fs::path scene = dir / "quad.obj";
  std::ofstream(scene) << "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n";
  auto meanOf = [&](const std::string& flags, const std::string& name) {
    const fs::path out = dir / name;
    EXPECT_EQ(run(kBinary + " render " + scene.string() + " --res 16 --spp 1 " + flags + " -o " + out.string()), 0)
        << lastStderr();
    const Image image = loadPfm(out.string());
    double sum = 0;
    for (const Color& c : image.pixels) sum += c.x + c.y + c.z;
    return sum / (3.0 * double(image.pixels.size()));
  };
  const double lit = meanOf("", "lit.pfm");
  EXPECT_NE(lastStderr().find("no lights: lit by a default directional light"), std::string::npos) << lastStderr();
  const double unlit = meanOf("--no-default-light", "unlit.pfm");
  EXPECT_NE(lastStderr().find("the image shows only emission, ambient and background"), std::string::npos)
      << lastStderr();
  // No #ambient either: unlit, the image is black; lit, the quad (the framed view's middle, seen
  // at a three-quarter angle and filling about a fifth of the picture) shows the default diffuse
  // 0.8 at the light's cosine.
  EXPECT_EQ(unlit, 0.0);
  EXPECT_GT(lit, 0.1) << "lit " << lit;
  // info says what render and view will do.
  const fs::path info = dir / "quad_info.txt";
  ASSERT_EQ(run(kBinary + " info " + scene.string() + " > " + info.string()), 0) << lastStderr();
  EXPECT_NE(readBytes(info).find("lights: none; render and view add a directional light"), std::string::npos)
      << readBytes(info);
}

TEST(RenderCommand, GridOverTheMemoryLimitIsRefusedClearly) {
  const fs::path out = tempDir() / "grid.png";
  EXPECT_NE(run(kBinary + " render " + kDefaultScene + " --grid 400 --grid-memory 16 -q -o " + out.string()), 0);
  EXPECT_NE(lastStderr().find("400x400x400"), std::string::npos) << lastStderr();
  EXPECT_NE(lastStderr().find("--grid-memory"), std::string::npos) << lastStderr();
  EXPECT_FALSE(fs::exists(out));
  // The same resolution passes with room for it, and renders the same picture as auto.
  ASSERT_EQ(run(kBinary + " render " + kDefaultScene + " --res 32x24 --spp 1 --grid 7x3x11 -q -o " +
                (tempDir() / "g1.pfm").string()),
            0);
  ASSERT_EQ(run(kBinary + " render " + kDefaultScene + " --res 32x24 --spp 1 -q -o " + (tempDir() / "g2.pfm").string()),
            0);
  EXPECT_EQ(readBytes(tempDir() / "g1.pfm"), readBytes(tempDir() / "g2.pfm"));
}

TEST(InfoCommand, PrintsDialectCountsBoundsAndGrid) {
  ASSERT_EQ(run(kBinary + " info " + kDefaultScene + " > " + (tempDir() / "info.txt").string()), 0);
  const std::string text = readBytes(tempDir() / "info.txt");
  EXPECT_NE(text.find("dialect: jhu"), std::string::npos) << text;
  EXPECT_NE(text.find("3 spheres"), std::string::npos) << text;
  EXPECT_NE(text.find("1 planes"), std::string::npos) << text;
  EXPECT_NE(text.find("grid: "), std::string::npos) << text;
  EXPECT_NE(text.find(" per primitive) over "), std::string::npos) << text;  // the density auto chose
  EXPECT_NE(text.find("occupancy: "), std::string::npos) << text;
  EXPECT_NE(text.find("nested: "), std::string::npos) << text;
  EXPECT_NE(text.find("blocks: "), std::string::npos) << text;
  // RAYGRID_SIMD=sse2 turns the blocks off, and info says so.
  ASSERT_EQ(run("RAYGRID_SIMD=sse2 " + kBinary + " info " + kDefaultScene + " > " + (tempDir() / "info2.txt").string()),
            0);
  const std::string baseline = readBytes(tempDir() / "info2.txt");
  EXPECT_NE(baseline.find("blocks: 0 blocks"), std::string::npos) << baseline;
  EXPECT_NE(baseline.find("RAYGRID_SIMD=sse2"), std::string::npos) << baseline;
}

TEST(InfoCommand, NffConesFlagReadsConesExactlyOrAsFacets) {
  const fs::path scene = tempDir() / "one_cone.nff";
  {
    std::ofstream out(scene);
    out << "l 0 1 20\nf 1 0 0 1 0 0 0 0\nc 0 0 0 1 0 2 0 0.5\n";
  }
  const fs::path exact = tempDir() / "cones0.txt", facets = tempDir() / "cones8.txt";
  ASSERT_EQ(run(kBinary + " info --nff-cones 0 " + scene.string() + " > " + exact.string()), 0) << lastStderr();
  ASSERT_EQ(run(kBinary + " info --nff-cones 8 " + scene.string() + " > " + facets.string()), 0) << lastStderr();
  EXPECT_NE(readBytes(exact).find("0 triangles, 0 spheres (0 ellipsoids), 1 cones"), std::string::npos)
      << readBytes(exact);
  EXPECT_NE(readBytes(facets).find("16 triangles, 0 spheres (0 ellipsoids), 0 cones"), std::string::npos)
      << readBytes(facets);
  // And the exact cone renders: the framing camera (the file gives none) sees it lit in the middle.
  const fs::path png = tempDir() / "cone.pfm";
  ASSERT_EQ(run(kBinary + " render --nff-cones 0 " + scene.string() + " --res 16 --spp 1 -q -o " + png.string()), 0)
      << lastStderr();
  EXPECT_GT(loadPfm(png.string()).at(8, 8).x, 0.0);
}

TEST(Subcommands, EverySceneReaderTakesTheSameGridAndDialectOptions) {
  // One definition (render_options.h) serves render, info, bench and view.
  for (const char* sub : {"render", "info", "bench", "view"}) {
    const fs::path out = tempDir() / (std::string(sub) + "_help.txt");
    ASSERT_EQ(run(kBinary + " " + sub + " --help > " + out.string()), 0) << sub;
    const std::string help = readBytes(out);
    for (const char* option : {"--grid ", "--grid-lambda", "--grid-nested", "--dialect", "--nff-cones"})
      EXPECT_NE(help.find(option), std::string::npos) << sub << " lacks " << option;
  }
}

TEST(RenderCommand, GridDensityOptionsGiveTheSameImage) {
  // A flat grid, a coarse top level and a finely nested one: the grid answers as the brute force
  // does whatever its shape, so the images are identical to the byte.
  const fs::path dir = tempDir();
  const std::string base = kBinary + " render " + kDefaultScene + " --res 40x30 --spp 2 --seed 5 -q";
  ASSERT_EQ(run(base + " -o " + (dir / "d.pfm").string()), 0);
  ASSERT_EQ(run(base + " --grid-nested 0 -o " + (dir / "flat.pfm").string()), 0);
  ASSERT_EQ(run(base + " --grid-lambda 0.05 --grid-nested 8 -o " + (dir / "fine.pfm").string()), 0);
  const std::string a = readBytes(dir / "d.pfm");
  EXPECT_GT(a.size(), 40u * 30u * 12u);
  EXPECT_EQ(a, readBytes(dir / "flat.pfm"));
  EXPECT_EQ(a, readBytes(dir / "fine.pfm"));
  // Out of range: refused with the option's name, no image.
  EXPECT_NE(run(base + " --grid-nested -1 -o " + (dir / "bad.pfm").string()), 0);
  EXPECT_NE(lastStderr().find("--grid-nested"), std::string::npos) << lastStderr();
  EXPECT_FALSE(fs::exists(dir / "bad.pfm"));
}

}  // namespace

namespace {

TEST(RenderCommand, ImpossibleResolutionIsRefusedBeforeAllocating) {
  const fs::path out = tempDir() / "huge.png";
  EXPECT_EQ(run(kBinary + " render " + kDefaultScene + " --res 65536x65536 -q -o " + out.string()), 1);
  EXPECT_NE(lastStderr().find("GiB of film"), std::string::npos) << lastStderr();
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace

namespace {

TEST(ViewCommand, ImpossibleResolutionIsRefusedBeforeOpeningAWindow) {
  EXPECT_EQ(run(kBinary + " view " + kDefaultScene + " --res 65536x65536"), 1);
  EXPECT_NE(lastStderr().find("GiB of film"), std::string::npos) << lastStderr();
  EXPECT_EQ(run(kBinary + " view " + kDefaultScene + " --res 0x3"), 1);
  EXPECT_NE(lastStderr().find("resolution '0x3'"), std::string::npos) << lastStderr();
}

}  // namespace
