// Image reading and writing: round trips per format, the atomic-write guarantee, and loading
// every texture format from small files made here (EXR ones by OpenEXR's own writers).
#include "raygrid/io/image_io.h"
#include "raygrid/math/ray.h"

#include <gtest/gtest.h>
#include <stb/stb_image_write.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfRgbaFile.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace raygrid {
namespace {

namespace fs = std::filesystem;

class ImageIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    m_dir = fs::temp_directory_path() /
            ("raygrid_image_io_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(m_dir);
    fs::create_directories(m_dir);
  }
  void TearDown() override { fs::remove_all(m_dir); }
  std::string file(const std::string& name) const { return (m_dir / name).string(); }

  // Only the named files remain: no temporary left behind.
  std::size_t entryCount() const {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(m_dir)) ++n;
    return n;
  }

  fs::path m_dir;
};

// A gradient with distinct values per channel and per row, so flips and swaps show.
Image testPattern(int w, int h) {
  Image image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) image.at(x, y) = Color((x + 0.5) / w, (y + 0.5) / h, ((x * 7 + y * 3) % 11) / 10.0);
  return image;
}

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

TEST_F(ImageIoTest, PfmRoundTripIsExactForFloatValues) {
  Image image = testPattern(7, 5);
  image.at(0, 0) = Color(-2.5, 1e6, 0.125);  // PFM keeps values outside [0, 1]
  saveImage(image, file("a.pfm"));
  const Image back = loadPfm(file("a.pfm"));
  ASSERT_EQ(back.width, 7);
  ASSERT_EQ(back.height, 5);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(back.pixels[i][c], double(float(image.pixels[i][c])));
}

TEST_F(ImageIoTest, PfmStoresRowsBottomToTopLittleEndian) {
  Image image(1, 2);
  image.at(0, 0) = Color(1, 1, 1);  // top row
  image.at(0, 1) = Color(0, 0, 0);  // bottom row
  saveImage(image, file("b.pfm"));
  std::ifstream in(file("b.pfm"), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string header = "PF\n1 2\n-1\n";
  ASSERT_EQ(bytes.substr(0, header.size()), header);
  ASSERT_EQ(bytes.size(), header.size() + 24);
  // The first stored row is the bottom one (zeros); then 1.0f = 0x3f800000 little-endian.
  EXPECT_EQ(bytes.substr(header.size(), 12), std::string(12, '\0'));
  EXPECT_EQ(bytes.substr(header.size() + 12, 4), std::string("\x00\x00\x80\x3f", 4));
}

TEST_F(ImageIoTest, PngRoundTripWithinOneStep) {
  const Image image = testPattern(9, 6);
  saveImage(image, file("a.png"));
  const Image back = loadImage(file("a.png"));
  ASSERT_EQ(back.width, 9);
  ASSERT_EQ(back.height, 6);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(back.pixels[i][c], image.pixels[i][c], 0.5 / 255 + 1e-9);
}

TEST_F(ImageIoTest, PngClampsOutOfRangeAndNan) {
  Image image(3, 1);
  image.at(0, 0) = Color(-1, 2, NAN);
  image.at(1, 0) = Color(1, 0, 0.5);
  saveImage(image, file("c.png"));
  const Image back = loadImage(file("c.png"));
  EXPECT_EQ(back.at(0, 0), Color(0, 1, 0));
  EXPECT_NEAR(back.at(1, 0).z, 128.0 / 255, 1e-12);
}

TEST_F(ImageIoTest, SrgbOptionEncodesMidGrey) {
  Image image(1, 1, Color(0.5, 0.5, 0.5));
  saveImage(image, file("s.png"), ImageWriteOptions{.srgb = true});
  const Image back = loadImage(file("s.png"));
  EXPECT_NEAR(back.at(0, 0).x, 188.0 / 255, 1e-12);  // sRGB(0.5) = 0.7354
}

TEST_F(ImageIoTest, PpmRoundTripAndHeader) {
  const Image image = testPattern(4, 3);
  saveImage(image, file("a.ppm"));
  std::ifstream in(file("a.ppm"), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes.substr(0, 11), "P6\n4 3\n255\n");
  EXPECT_EQ(bytes.size(), 11u + 36u);
  const Image back = loadImage(file("a.ppm"));
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(back.pixels[i][c], image.pixels[i][c], 0.5 / 255 + 1e-9);
}

TEST_F(ImageIoTest, UnknownExtensionLeavesExistingFileAlone) {
  writeBytes(file("keep.tiff"), "precious");
  EXPECT_THROW(saveImage(testPattern(2, 2), file("keep.tiff")), std::runtime_error);
  std::ifstream in(file("keep.tiff"));
  std::string text;
  in >> text;
  EXPECT_EQ(text, "precious");
  EXPECT_EQ(entryCount(), 1u);
}

TEST_F(ImageIoTest, FailedRenameLeavesTargetAndNoTemporary) {
  // A directory where the file should go: the rename fails after the temporary was written.
  fs::create_directories(m_dir / "out.png" / "inside");
  EXPECT_THROW(saveImage(testPattern(2, 2), file("out.png")), std::runtime_error);
  EXPECT_TRUE(fs::is_directory(m_dir / "out.png" / "inside"));
  EXPECT_EQ(entryCount(), 1u);
}

TEST_F(ImageIoTest, MissingFolderFailsNamingThePath) {
  const std::string path = file("no/such/dir/x.png");
  try {
    saveImage(testPattern(2, 2), path);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_EQ(entryCount(), 0u);
}

TEST_F(ImageIoTest, OverwriteReplacesExistingFile) {
  saveImage(Image(2, 2, Color(1, 0, 0)), file("o.png"));
  saveImage(Image(3, 1, Color(0, 1, 0)), file("o.png"));
  const Image back = loadImage(file("o.png"));
  EXPECT_EQ(back.width, 3);
  EXPECT_EQ(back.at(0, 0), Color(0, 1, 0));
  EXPECT_EQ(entryCount(), 1u);
}

TEST_F(ImageIoTest, EmptyImageIsRejected) {
  EXPECT_THROW(saveImage(Image(), file("e.png")), std::runtime_error);
  EXPECT_EQ(entryCount(), 0u);
}

// 2×2 with known texels: top-left red, top-right green, bottom-left blue, bottom-right white.
const unsigned char kQuad[12] = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};

void expectQuad(const Image& image, double tolerance) {
  ASSERT_EQ(image.width, 2);
  ASSERT_EQ(image.height, 2);
  const Color want[4] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(image.pixels[i][c], want[i][c], tolerance) << "texel " << i;
}

TEST_F(ImageIoTest, LoadsBmp) {
  ASSERT_TRUE(stbi_write_bmp(file("q.bmp").c_str(), 2, 2, 3, kQuad));
  expectQuad(loadImage(file("q.bmp")), 0);
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// What a render must not do with a corrupt texture: load a BMP cut short (stb_image would pad it
// with black), or allocate what a damaged header claims (here 6,815,808 x 64 texels, 10 GB once
// loaded, from a 12 KB file: a case the fuzzing found).
TEST_F(ImageIoTest, TruncatedOrOversizedBmpIsAnErrorNamingThePath) {
  std::vector<unsigned char> pixels(64 * 64 * 3, 128);
  ASSERT_TRUE(stbi_write_bmp(file("whole.bmp").c_str(), 64, 64, 3, pixels.data()));
  const std::string whole = readBytes(file("whole.bmp"));
  EXPECT_EQ(loadImage(file("whole.bmp")).width, 64);  // the check passes an intact file
  auto expectError = [&](const std::string& name, const std::string& bytes, const std::string& what) {
    writeBytes(file(name), bytes);
    try {
      loadImage(file(name));
      ADD_FAILURE() << name << ": expected an error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(file(name)), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expectError("short.bmp", whole.substr(0, whole.size() - 100), "truncated BMP");
  std::string wide = whole;
  wide[20] = char(0x68);  // width 64 -> 0x680040
  expectError("wide.bmp", wide, "6815808x64");
}

TEST_F(ImageIoTest, LoadsTga) {
  ASSERT_TRUE(stbi_write_tga(file("q.tga").c_str(), 2, 2, 3, kQuad));
  expectQuad(loadImage(file("q.tga")), 0);
}

TEST_F(ImageIoTest, LoadsJpeg) {
  // JPEG is lossy and subsamples chroma; a flat image survives nearly intact.
  unsigned char flat[8 * 8 * 3];
  for (int i = 0; i < 64; ++i) flat[3 * i] = 200, flat[3 * i + 1] = 100, flat[3 * i + 2] = 50;
  ASSERT_TRUE(stbi_write_jpg(file("q.jpg").c_str(), 8, 8, 3, flat, 100));
  const Image image = loadImage(file("q.jpg"));
  ASSERT_EQ(image.width, 8);
  EXPECT_NEAR(image.at(3, 3).x, 200.0 / 255, 3.0 / 255);
  EXPECT_NEAR(image.at(3, 3).y, 100.0 / 255, 3.0 / 255);
  EXPECT_NEAR(image.at(3, 3).z, 50.0 / 255, 3.0 / 255);
}

TEST_F(ImageIoTest, LoadsGreyscalePngAsGrey) {
  const unsigned char grey[4] = {0, 51, 102, 255};
  ASSERT_TRUE(stbi_write_png(file("g.png").c_str(), 2, 2, 1, grey, 2));
  const Image image = loadImage(file("g.png"));
  EXPECT_EQ(image.at(1, 0), Color(0.2, 0.2, 0.2));
}

TEST_F(ImageIoTest, LoadsBinaryP6) {
  writeBytes(file("q.ppm"),
             std::string("P6\n# made by hand\n2 2\n255\n") + std::string(reinterpret_cast<const char*>(kQuad), 12));
  expectQuad(loadImage(file("q.ppm")), 0);
}

TEST_F(ImageIoTest, Loads16BitP6WithFullPrecision) {
  writeBytes(file("w.ppm"), std::string("P6\n1 1\n65535\n\x12\x34\x56\x78\x9a\xbc", 19));
  const Image image = loadImage(file("w.ppm"));
  EXPECT_NEAR(image.at(0, 0).x, 0x1234 / 65535.0, 1e-12);
  EXPECT_NEAR(image.at(0, 0).z, 0x9abc / 65535.0, 1e-12);
}

TEST_F(ImageIoTest, LoadsBinaryP5WithSmallMaxval) {
  writeBytes(file("g.pgm"), std::string("P5 2 1 15\n\x00\x0f", 12));
  const Image image = loadImage(file("g.pgm"));
  EXPECT_EQ(image.at(0, 0), Color(0, 0, 0));
  EXPECT_EQ(image.at(1, 0), Color(1, 1, 1));
}

TEST_F(ImageIoTest, TruncatedBinaryPpmIsAnError) {
  writeBytes(file("t.ppm"), "P6\n2 2\n255\nabc");
  EXPECT_THROW(loadImage(file("t.ppm")), std::runtime_error);
}

TEST_F(ImageIoTest, LoadsAsciiP3WithCommentsAndMaxval) {
  writeBytes(file("q.ppm"), "P3\n# a comment\n2 2 # inline\n15\n15 0 0  0 15 0\n0 0 15\n15 15 15\n");
  expectQuad(loadImage(file("q.ppm")), 0);
}

TEST_F(ImageIoTest, LoadsAsciiP2AsGrey) {
  writeBytes(file("g.pgm"), "P2 2 1 4 0 1\n");
  const Image image = loadImage(file("g.pgm"));
  EXPECT_EQ(image.at(1, 0), Color(0.25, 0.25, 0.25));
}

TEST_F(ImageIoTest, TruncatedAsciiP3IsAnError) {
  writeBytes(file("t.ppm"), "P3\n2 2\n255\n1 2 3\n");
  EXPECT_THROW(loadImage(file("t.ppm")), std::runtime_error);
}

TEST_F(ImageIoTest, MissingAndCorruptFilesNameThePath) {
  for (const std::string name : {"missing.png", "corrupt.png"}) {
    if (name == "corrupt.png") writeBytes(file(name), "not an image at all");
    try {
      loadImage(file(name));
      FAIL() << "expected an exception for " << name;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(file(name)), std::string::npos) << e.what();
    }
  }
}

TEST_F(ImageIoTest, LoadImageReadsPfmToo) {
  const Image image = testPattern(3, 2);
  saveImage(image, file("l.pfm"));
  const Image back = loadImage(file("l.pfm"));
  EXPECT_NEAR(back.at(2, 1).y, image.at(2, 1).y, 1e-7);
}

TEST_F(ImageIoTest, ExrRoundTripIsExactForFloatValues) {
  Image image = testPattern(7, 5);
  image.at(0, 0) = Color(-2.5, 1e6, 0.125);  // EXR keeps values outside [0, 1]
  image.at(6, 4) = Color(kInfinity, 0.1, 1.0 / 3.0);
  saveImage(image, file("a.exr"));
  const Image back = loadImage(file("a.exr"));
  ASSERT_EQ(back.width, 7);
  ASSERT_EQ(back.height, 5);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(back.pixels[i][c], double(float(image.pixels[i][c]))) << i;
  EXPECT_EQ(entryCount(), 1u);
}

TEST_F(ImageIoTest, ExrIsZipCompressedFloatRgbAsOpenExrReadsIt) {
  const Image image = testPattern(16, 9);
  saveImage(image, file("h.exr"));
  Imf::InputFile in(file("h.exr").c_str());
  EXPECT_EQ(in.header().compression(), Imf::ZIP_COMPRESSION);
  const Imath::Box2i window = in.header().dataWindow();
  EXPECT_EQ(window.min, Imath::V2i(0, 0));
  EXPECT_EQ(window.max, Imath::V2i(15, 8));
  int channels = 0;
  for (auto it = in.header().channels().begin(); it != in.header().channels().end(); ++it, ++channels)
    EXPECT_EQ(it.channel().type, Imf::FLOAT) << it.name();
  EXPECT_EQ(channels, 3);
  // OpenEXR's own reading of the green channel, pixel (3, 7): row 7 from the top.
  std::vector<float> green(16 * 9);
  Imf::FrameBuffer frame;
  frame.insert("G", Imf::Slice::Make(Imf::FLOAT, green.data(), window));
  in.setFrameBuffer(frame);
  in.readPixels(0, 8);
  EXPECT_EQ(green[7 * 16 + 3], float(image.at(3, 7).y));
}

TEST_F(ImageIoTest, LoadsHalfRgbaExrWithAnOffsetDataWindow) {
  // The quad's texels in half floats (0 and 1 are exact), alpha 0.5, its data window at (5, -3).
  const Imath::Box2i window(Imath::V2i(5, -3), Imath::V2i(6, -2));
  Imf::Rgba texels[4];
  for (int i = 0; i < 4; ++i)
    texels[i] = Imf::Rgba(kQuad[3 * i] / 255.0f, kQuad[3 * i + 1] / 255.0f, kQuad[3 * i + 2] / 255.0f, 0.5f);
  {
    Imf::RgbaOutputFile out(file("q.exr").c_str(), window, window, Imf::WRITE_RGBA);
    // OpenEXR addresses pixel (x, y) at base + x + 2 y: base lies outside the array, so it is
    // computed as an address (a pointer past an array's bounds is undefined, and UBSan says so).
    const std::intptr_t offset = std::intptr_t(window.min.x + window.min.y * 2) * std::intptr_t(sizeof(Imf::Rgba));
    out.setFrameBuffer(reinterpret_cast<Imf::Rgba*>(reinterpret_cast<std::intptr_t>(texels) - offset), 1, 2);
    out.writePixels(2);
  }
  expectQuad(loadImage(file("q.exr")), 0.0);
}

TEST_F(ImageIoTest, LoadsLuminanceExrAsGrey) {
  Imf::Header header(2, 1);
  header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
  const float y[2] = {0.25f, 4.0f};
  Imf::FrameBuffer frame;
  frame.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(y)), sizeof(float), 0));
  {
    Imf::OutputFile out(file("y.exr").c_str(), header);
    out.setFrameBuffer(frame);
    out.writePixels(1);
  }
  const Image back = loadImage(file("y.exr"));
  ASSERT_EQ(back.width, 2);
  EXPECT_EQ(back.at(0, 0), Color(0.25));
  EXPECT_EQ(back.at(1, 0), Color(4.0));
}

TEST_F(ImageIoTest, TruncatedOrChannelLessExrIsAnErrorNamingThePath) {
  saveImage(testPattern(64, 64), file("full.exr"));
  std::ifstream in(file("full.exr"), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (std::size_t keep : {std::size_t(4), std::size_t(40), bytes.size() / 2, bytes.size() - 1}) {
    writeBytes(file("cut.exr"), bytes.substr(0, keep));
    try {
      loadImage(file("cut.exr"));
      ADD_FAILURE() << "expected an exception for " << keep << " of " << bytes.size() << " bytes";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(file("cut.exr")), std::string::npos) << e.what();
    }
  }

  Imf::Header header(1, 1);
  header.channels().insert("Z", Imf::Channel(Imf::FLOAT));
  float z = 1;
  Imf::FrameBuffer frame;
  frame.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(&z), sizeof(float), sizeof(float)));
  {
    Imf::OutputFile out(file("z.exr").c_str(), header);
    out.setFrameBuffer(frame);
    out.writePixels(1);
  }
  try {
    loadImage(file("z.exr"));
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file("z.exr")), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("R, G, B or Y"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace raygrid
