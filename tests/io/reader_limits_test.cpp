// The readers' defences in process: OBJ's finite numbers and text, byte-order marks, 64-bit line
// numbers, the texture budget and the payload checks made before anything is allocated.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>

#include "ray_test_support.h"
#include "raygrid/io/image_io.h"
#include "raygrid/io/nff_reader.h"
#include "raygrid/io/obj_reader.h"
#include "raygrid/io/ray_lexer.h"
#include "raygrid/io/scene_error.h"
#include "raygrid/io/scene_loader.h"

namespace raygrid::testing {
namespace {

// Line numbers past 2^31 (a file of 2 GiB of newlines) may not overflow.
static_assert(std::is_same_v<decltype(SourceLocation::line), std::int64_t>);
static_assert(std::is_same_v<decltype(RayToken::line), std::int64_t>);

std::string loadError(const std::string& path) {
  try {
    loadScene(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error reading " << path;
  return {};
}

TEST(ReaderLimits, ObjRefusesNonFiniteNumbersAtTheirLine) {
  ScratchDir dir;
  const std::string tri = "f 1 2 3\n";
  EXPECT_NE(loadError(dir.write("a.obj", "v 0 0 0\nv 1 0 0\n# c\nv 0 nan 0\n" + tri))
                .find("a.obj:4:5: error: vertex coordinate 'nan' is not a finite number"),
            std::string::npos);
  EXPECT_NE(loadError(dir.write("b.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 inf\n" + tri))
                .find("b.obj:4:8: error: normal coordinate 'inf' is not a finite number"),
            std::string::npos);
  EXPECT_NE(loadError(dir.write("c.obj", "vt 0 0\nvt -inf 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\n" + tri))
                .find("c.obj:2:4: error: texture coordinate '-inf' is not a finite number"),
            std::string::npos);
  EXPECT_NE(loadError(dir.write("d.obj", "v 0 0 1e999\n" + tri)).find("d.obj:1:7: error: vertex coordinate '1e999'"),
            std::string::npos);
  // Signs, exponents and Windows line ends are numbers still.
  EXPECT_EQ(loadScene(dir.write("e.obj", "v +1 0 0\r\nv 0 -1e-3 0\r\nv 0 0 1.5E2\r\n" + tri)).triangles.size(), 1u);
}

TEST(ReaderLimits, ObjRefusesBinaryData) {
  ScratchDir dir;
  std::string junk;
  std::uint32_t x = 12345;
  for (int i = 0; i < 65536; ++i) {
    x = x * 1664525u + 1013904223u;
    junk += char(x >> 24);
  }
  junk[100] = '\0';
  EXPECT_NE(loadError(dir.write("junk.obj", junk)).find("junk.obj: error: binary data, not an OBJ mesh"),
            std::string::npos);
}

TEST(ReaderLimits, AByteOrderMarkIsNoPartOfTheFirstLine) {
  ScratchDir dir;
  const std::string bom = "\xEF\xBB\xBF";
  const SceneDesc obj = loadScene(dir.write("bom.obj", bom + "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  EXPECT_EQ(obj.triangles.size(), 1u);
  const SceneDesc nff = loadScene(dir.write("bom.nff", bom + "s 0 0 0 1\n"));
  EXPECT_EQ(nff.spheres.size(), 1u);
  EXPECT_EQ(readNffText(bom + "s 0 0 0 1\n", "mem.nff").spheres.size(), 1u);
}

TEST(ReaderLimits, TexturesKeepThePrecisionTheyWereReadIn) {
  ScratchDir dir;
  std::uint64_t budget = kTextureBudgetBytes;
  // 8-bit: 3 bytes a texel, each value byte * (1/255) exactly as a double.
  const std::string ppm =
      std::string("P6\n2 1\n255\n") + char(255) + char(128) + char(1) + char(0) + char(7) + char(200);
  const TextureImage t8 = loadTexture(dir.write("a.ppm", ppm), budget);
  EXPECT_EQ(t8.bytes(), 6u);
  EXPECT_EQ(budget, kTextureBudgetBytes - 6);
  EXPECT_EQ(t8.at(0, 0), Color(255, 128, 1) * (1.0 / 255.0));
  EXPECT_EQ(t8.at(1, 0), Color(0, 7, 200) * (1.0 / 255.0));
  // A maxval of its own: the scale is 1/maxval.
  const TextureImage t9 = loadTexture(dir.write("b.pgm", "P2\n1 1\n9\n4\n"), budget);
  EXPECT_EQ(t9.at(0, 0), Color(4.0 * (1.0 / 9.0)));
  // 16-bit: 6 bytes a texel.
  const TextureImage t16 = loadTexture(dir.write("c.pgm", std::string("P5\n1 1\n65535\n") + char(1) + char(2)), budget);
  EXPECT_EQ(t16.bytes(), 6u);
  EXPECT_EQ(t16.at(0, 0), Color(258.0 * (1.0 / 65535.0)));
  // PFM: floats, not doubles.
  const float v = 0.1f;
  std::string pfm = "PF\n1 1\n-1\n";
  for (int c = 0; c < 3; ++c) pfm.append(reinterpret_cast<const char*>(&v), 4);
  const TextureImage tf = loadTexture(dir.write("d.pfm", pfm), budget);
  EXPECT_EQ(tf.bytes(), 12u);
  EXPECT_EQ(tf.at(0, 0), Color(double(v)));
  // loadImage gives the same values as Colors.
  EXPECT_EQ(loadImage(dir.path() / "a.ppm").at(1, 0), t8.at(1, 0));
}

TEST(ReaderLimits, OneBudgetForEveryTextureOfAScene) {
  ScratchDir dir;
  const std::string path = dir.write("a.ppm", std::string("P6\n2 1\n255\n") + std::string(6, char(9)));
  std::uint64_t budget = 11;
  EXPECT_NO_THROW(loadTexture(path, budget));
  EXPECT_EQ(budget, 5u);
  try {
    loadTexture(path, budget);
    ADD_FAILURE() << "over the budget";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("MiB a scene's textures may take together"), std::string::npos) << e.what();
  }
  EXPECT_EQ(budget, 5u);
}

TEST(ReaderLimits, AHeaderMayNotClaimMoreThanItsFileHolds) {
  ScratchDir dir;
  std::uint64_t budget = kTextureBudgetBytes;
  auto error = [&](const std::string& name, const std::string& bytes) {
    try {
      loadTexture(dir.write(name, bytes), budget);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("a.ppm", "P6\n16384 16384\n255\n").find("truncated PNM data"), std::string::npos);
  EXPECT_NE(error("b.ppm", "P3\n1000 1000\n255\n1 2 3\n").find("truncated PNM data"), std::string::npos);
  EXPECT_NE(error("c.pfm", "PF\n16384 16384\n-1\n").find("truncated PFM data"), std::string::npos);
  // A PNG header (IHDR) of 16384 x 16384 RGB in a file of a few dozen bytes.
  const unsigned char png[] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a, 0, 0,    0,   13,  'I',
                               'H',  'D', 'R', 0,   0,    0x40, 0,    0,    0, 0x40, 0,   8,   2,
                               0,    0,   0,   0,   0,    0,    0,    0,    0, 'I',  'D', 'A', 'T'};
  EXPECT_NE(error("d.png", std::string(reinterpret_cast<const char*>(png), sizeof png)).find("more than any file of"),
            std::string::npos);
  EXPECT_EQ(budget, kTextureBudgetBytes);
}

// Found by fuzzing: OpenEXR allocates a header attribute at the size the file claims before
// reading it, 1.6 GB for this file of 40 bytes.
TEST(ReaderLimits, AnExrHeaderAttributeMayNotClaimMoreThanTheFileHolds) {
  ScratchDir dir;
  std::string exr("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);
  exr += std::string("comment\0string\0", 15) + std::string("\x00\x00\x68\x61", 4) + "abcd";
  const std::string path = dir.write("huge.exr", exr);
  std::uint64_t budget = kTextureBudgetBytes;
  try {
    loadTexture(path, budget);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("a header attribute claims 1634205696 bytes, more than the 4 left"),
              std::string::npos)
        << e.what();
  }
}

TEST(ReaderLimits, MessagesQuoteALinesWorth) {
  const std::string token(100000, 'q');
  EXPECT_EQ(quotedToken(token), std::string(kMaxQuotedToken, 'q') + "... (100000 bytes)");
  EXPECT_EQ(quotedToken("a\x01z"), "a?z");
  const SceneError e({"f.ray", 3, 150000}, "bad", token);
  const std::string what = e.what();
  EXPECT_LT(what.size(), 300u);
  EXPECT_NE(what.find("f.ray:3:150000: error: bad\n  " + std::string(kMaxQuotedLine, 'q') + " ..."), std::string::npos);
}

}  // namespace
}  // namespace raygrid::testing
