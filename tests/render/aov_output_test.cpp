// 'render --aov' end to end: counts in PFM as numbers, the same counts in PNG through the colour
// map (its ends on the image's smallest and largest counts, or on --aov-max), their range on
// stderr, the same bytes for any thread count, and no exposure or tone curve on any of them.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "raygrid/io/image_io.h"
#include "raygrid/render/aov_heatmap.h"
#include "raygrid/render/colour_map.h"

using namespace raygrid;
namespace fs = std::filesystem;

namespace {

const std::string kScene = std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray";

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("raygrid_aov_output_" + std::to_string(getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string readFile(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Renders the default scene's `aov` into `out` (with -q unless told otherwise); returns the exit
// status, stderr in `err`.
int render(const TempDir& dir, const std::string& aov, const fs::path& out, const std::string& extra, std::string& err,
           bool quiet = true) {
  const fs::path errPath = dir.path / "stderr.txt";
  const std::string cmd = std::string("'") + RAYGRID_BINARY + "' render '" + kScene + "' --res 64x48 --aov " + aov +
                          (quiet ? " -q " : " ") + extra + " -o '" + out.string() + "' 2> '" + errPath.string() + "'";
  const int status = std::system(cmd.c_str());
  err = readFile(errPath);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int byte(double v) { return int(std::lround(std::clamp(v, 0.0, 1.0) * 255)); }

bool sameBytes(const Color& png, const Color& expected) {
  return byte(png.x) == byte(expected.x) && byte(png.y) == byte(expected.y) && byte(png.z) == byte(expected.z);
}

}  // namespace

TEST(AovOutput, PngShowsThePfmsCountsThroughTheColourMapWithTheirRangeOnStderr) {
  TempDir dir;
  for (const std::string aov : {"cells", "tests"}) {
    std::string err;
    ASSERT_EQ(render(dir, aov, dir.path / "counts.pfm", "", err, false), 0) << err;
    const Image counts = loadPfm((dir.path / "counts.pfm").string());
    const AovRange range = aovRange(counts);
    ASSERT_GT(range.max, range.min);
    for (const Color& c : counts.pixels) ASSERT_EQ(c.x, std::floor(c.x)) << "counts are whole numbers";
    const std::string legend = aovLegendText(aov == "cells" ? Aov::Cells : Aov::Tests, range, range.max) + "\n";
    EXPECT_NE(err.find("\n" + legend), std::string::npos) << err;
    // -q: nothing at all on stderr, the legend included.
    ASSERT_EQ(render(dir, aov, dir.path / "counts.pfm", "", err), 0) << err;
    EXPECT_EQ(err, "");

    ASSERT_EQ(render(dir, aov, dir.path / "counts.png", "", err), 0) << err;
    const Image png = loadImage((dir.path / "counts.png").string());
    ASSERT_EQ(png.pixels.size(), counts.pixels.size());
    int atMax = 0, atZero = 0;
    for (std::size_t i = 0; i < png.pixels.size(); ++i) {
      const double c = counts.pixels[i].x;
      ASSERT_TRUE(sameBytes(png.pixels[i], viridis(c / range.max))) << aov << " pixel " << i << " count " << c;
      atMax += c == range.max;
      atZero += c == 0;
    }
    // The map's ends are on the image: its largest count in the top colour, and for cells the
    // rays that miss the grid's box (no cell) in the bottom one. Every ray tests the scene's
    // plane, so no pixel has 0 tests.
    EXPECT_GT(atMax, 0);
    if (aov == "cells")
      EXPECT_GT(atZero, 0);
    else
      EXPECT_EQ(atZero, 0);

    // With --aov-max the scale is the one asked for: half the max puts every count from there
    // on in the top colour.
    const double half = std::ceil(range.max / 2);
    ASSERT_EQ(render(dir, aov, dir.path / "half.png", "--aov-max " + std::to_string(int(half)), err), 0) << err;
    const Image halfPng = loadImage((dir.path / "half.png").string());
    for (std::size_t i = 0; i < png.pixels.size(); ++i)
      ASSERT_TRUE(sameBytes(halfPng.pixels[i], viridis(counts.pixels[i].x / half))) << i;
  }
}

TEST(AovOutput, EveryAovWritesTheSameBytesForOneAndTwoThreads) {
  TempDir dir;
  for (const std::string aov : {"cells", "tests", "normal", "albedo", "prim", "depth"}) {
    for (const std::string ext : {".png", ".pfm"}) {
      std::string err;
      ASSERT_EQ(render(dir, aov, dir.path / ("one" + ext), "--threads 1", err), 0) << err;
      ASSERT_EQ(render(dir, aov, dir.path / ("two" + ext), "--threads 2", err), 0) << err;
      EXPECT_EQ(readFile(dir.path / ("one" + ext)), readFile(dir.path / ("two" + ext))) << aov << ext;
    }
  }
}

TEST(AovOutput, ExposureAndToneCurveLeaveEveryAovAsItIs) {
  TempDir dir;
  const std::string tone = "--exposure 2 --tonemap reinhard --spp 1";
  std::string err;
  // The options do change the colour's PNG, so an AOV that stays the same was spared them.
  ASSERT_EQ(render(dir, "color", dir.path / "plain.png", "--spp 1", err), 0) << err;
  ASSERT_EQ(render(dir, "color", dir.path / "toned.png", tone, err), 0) << err;
  EXPECT_NE(readFile(dir.path / "plain.png"), readFile(dir.path / "toned.png"));
  for (const std::string aov : {"cells", "tests", "normal", "albedo", "prim", "depth"}) {
    for (const std::string ext : {".png", ".pfm"}) {
      ASSERT_EQ(render(dir, aov, dir.path / ("plain" + ext), "--spp 1", err), 0) << err;
      ASSERT_EQ(render(dir, aov, dir.path / ("toned" + ext), tone, err), 0) << err;
      EXPECT_EQ(readFile(dir.path / ("plain" + ext)), readFile(dir.path / ("toned" + ext))) << aov << ext;
    }
  }
}
