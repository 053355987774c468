// A scene without a camera is framed from in front, above and to the side: a square lying in
// y = 0, which the old camera along -z saw edge-on (a black image), fills the picture lit.
#include <gtest/gtest.h>

#include <string>

#include "cli_test_support.h"
#include "raygrid/io/image_io.h"

namespace raygrid::clitest {
namespace {

// The share of pixels that are not black, and the mean value.
struct Coverage {
  double lit = 0, mean = 0;
};

Coverage coverage(const Image& image) {
  Coverage c;
  for (const Color& p : image.pixels) {
    c.lit += maxComponent(p) > 0.02 ? 1 : 0;
    c.mean += (p.x + p.y + p.z) / 3;
  }
  c.lit /= double(image.pixels.size());
  c.mean /= double(image.pixels.size());
  return c;
}

TEST(FramingCamera, AFlatSquareOnTheFloorIsSeenFromAbove) {
  Scratch dir("framing_square");
  // Two triangles in y = 0, no camera, no light: framed and lit by default.
  writeText(dir / "floor.ray",
            "#vertex -1 0 -1  0 1 0  0 0\n#vertex 1 0 -1  0 1 0  1 0\n#vertex 1 0 1  0 1 0  1 1\n"
            "#vertex -1 0 1  0 1 0  0 1\n#shape_triangle -1 0 2 1\n#shape_triangle -1 0 3 2\n");
  const RunResult r = runRaygrid(dir, "render floor.ray --res 64 --spp 1 -o floor.pfm");
  ASSERT_EQ(r.status, 0) << r.err;
  const Coverage c = coverage(loadPfm((dir / "floor.pfm").string()));
  EXPECT_GT(c.lit, 0.25) << "the square covers a good part of the picture";
  EXPECT_GT(c.mean, 0.1);
  // info says where the framing camera looks from: above the floor.
  const RunResult info = runRaygrid(dir, "info floor.ray");
  EXPECT_NE(info.out.find("camera: framed"), std::string::npos) << info.out;
}

TEST(FramingCamera, ThePublicSquareRendersLit) {
  const fs::path square = publicScenes() / "uva" / "square.ray";
  if (!fs::exists(square)) GTEST_SKIP() << "no " << square;
  Scratch dir("framing_public_square");
  const RunResult r = runRaygrid(dir, "render '" + square.string() + "' --res 64 --spp 1 -o square.pfm");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_GT(coverage(loadPfm((dir / "square.pfm").string())).lit, 0.25);
}

}  // namespace
}  // namespace raygrid::clitest
