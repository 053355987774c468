// Exposure and tone curves, and the command line applying them to 8-bit outputs only.
#include "raygrid/render/tone_map.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "raygrid/io/image_io.h"

using namespace raygrid;

namespace {

TEST(ToneMap, TheDefaultIsTheIdentityAndExposureScalesByPowersOfTwo) {
  const Color c(0.25, 2.0, -0.5);
  EXPECT_EQ(toneMap(c, ToneMapping{}), c);
  EXPECT_EQ(toneMap(c, ToneMapping{1, ToneCurve::Clamp}), Color(0.5, 4.0, -1.0));
  EXPECT_EQ(toneMap(c, ToneMapping{-2, ToneCurve::Clamp}), Color(0.0625, 0.5, -0.125));
}

TEST(ToneMap, ReinhardAndAcesAreMonotoneAndFitEveryValueBelowOne) {
  EXPECT_DOUBLE_EQ(toneMap(Color(1.0), ToneMapping{0, ToneCurve::Reinhard}).x, 0.5);
  EXPECT_DOUBLE_EQ(toneMap(Color(0.0), ToneMapping{0, ToneCurve::Aces}).x, 0.0);
  for (ToneCurve curve : {ToneCurve::Reinhard, ToneCurve::Aces}) {
    double previous = -1;
    for (double v = 0; v < 1000; v = v * 1.5 + 0.01) {
      const double mapped = toneMap(Color(v), ToneMapping{0, curve}).x;
      EXPECT_GE(mapped, previous) << v;
      EXPECT_LE(mapped, 1.0) << v;
      previous = mapped;
    }
    EXPECT_GT(previous, 0.99);  // highlights approach white
    EXPECT_TRUE(std::isnan(toneMap(Color(std::numeric_limits<double>::quiet_NaN()), ToneMapping{0, curve}).x));
  }
}

int run(const std::string& cmd) {
  const int status = std::system((cmd + " 2>/dev/null").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ToneMap, TheCommandLineMapsPngAndLeavesPfmLinear) {
  const auto dir = std::filesystem::temp_directory_path() / ("raygrid_tone_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string base =
      std::string(RAYGRID_BINARY) + " render " + RAYGRID_SOURCE_DIR + "/scenes/default.ray --res 32x24 --spp 1 -q ";
  const std::string plain = (dir / "plain.png").string(), bright = (dir / "bright.png").string();
  const std::string plainPfm = (dir / "plain.pfm").string(), brightPfm = (dir / "bright.pfm").string();
  ASSERT_EQ(run(base + "-o " + plain), 0);
  ASSERT_EQ(run(base + "--exposure 1 --tonemap reinhard -o " + bright), 0);
  ASSERT_EQ(run(base + "-o " + plainPfm), 0);
  ASSERT_EQ(run(base + "--exposure 1 --tonemap reinhard -o " + brightPfm), 0);
  const Image linear = loadPfm(plainPfm);
  const Image linear2 = loadPfm(brightPfm);
  const Image a = loadImage(plain), b = loadImage(bright);
  ASSERT_EQ(linear.pixels.size(), b.pixels.size());
  int checked = 0;
  for (std::size_t i = 0; i < linear.pixels.size(); ++i) {
    ASSERT_EQ(linear.pixels[i], linear2.pixels[i]) << "PFM pixel " << i << " was tone mapped";
    const double v = linear.pixels[i].x;
    if (v > 0.05 && v < 3) {
      // 8 bits: the reinhard curve of twice the film value, to rounding.
      EXPECT_NEAR(b.pixels[i].x, 2 * v / (1 + 2 * v), 0.5 / 255 + 1e-6) << i;
      EXPECT_NEAR(a.pixels[i].x, std::min(v, 1.0), 0.5 / 255 + 1e-6) << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
  EXPECT_NE(run(base + "--tonemap filmic -o " + plain), 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
