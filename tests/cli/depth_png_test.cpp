// --aov depth into an 8-bit image: distances mapped from the nearest hit (white) to the farthest
// (grey), black where nothing was hit, and said so on stderr; .pfm keeps the distances.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "cli_test_support.h"
#include "raygrid/cli/depth_preview.h"
#include "raygrid/io/image_io.h"

namespace raygrid::clitest {
namespace {

TEST(DepthPng, MapsTheNearestToTheFarthestHitAndSaysSo) {
  Scratch dir("depth_png");
  const std::string base = "render '" + kDefaultScene + "' --aov depth --res 64x48";
  RunResult r = runRaygrid(dir, base + " -o depth.pfm");
  ASSERT_EQ(r.status, 0) << r.err;
  r = runRaygrid(dir, base + " -o depth.png");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("depth mapped to 8 bits"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(".pfm or .exr"), std::string::npos) << r.err;

  const Image distances = loadPfm((dir / "depth.pfm").string());
  const Image png = loadImage((dir / "depth.png").string());
  ASSERT_EQ(png.width, distances.width);
  ASSERT_EQ(png.height, distances.height);
  double nearest = INFINITY, farthest = 0;
  for (const Color& c : distances.pixels)
    if (std::isfinite(c.x)) nearest = std::min(nearest, c.x), farthest = std::max(farthest, c.x);
  ASSERT_LT(nearest, farthest);
  int white = 0, distinct = 0, previous = -1;
  std::vector<int> seen(256, 0);
  for (std::size_t i = 0; i < png.pixels.size(); ++i) {
    const double d = distances.pixels[i].x;
    const int byte = int(std::lround(png.pixels[i].x * 255));
    const double expected = std::isfinite(d) ? 1.0 - (1.0 - kFarthestGrey) * (d - nearest) / (farthest - nearest) : 0.0;
    ASSERT_NEAR(png.pixels[i].x, expected, 0.5 / 255 + 1e-9) << "pixel " << i << " depth " << d;
    white += byte == 255;
    seen[std::size_t(byte)] = 1;
    previous = byte;
  }
  (void)previous;
  for (int s : seen) distinct += s;
  EXPECT_LT(white, int(png.pixels.size()) / 4) << "mostly white, as the clamped depth was";
  EXPECT_GT(distinct, 32) << "a depth picture has many levels";
}

}  // namespace
}  // namespace raygrid::clitest
