#include "raygrid/io/exr_io.h"

#include "raygrid/io/image_io.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <exception>
#include <map>
#include <memory>
#include <stdexcept>

namespace raygrid {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw std::runtime_error("image '" + path + "': " + why);
}

// OpenEXR writes through a stream; this one grows a byte vector, so that the file reaches the
// disk only through image_io's temporary-then-rename write.
class MemoryOStream : public Imf::OStream {
 public:
  MemoryOStream() : Imf::OStream("memory") {}
  void write(const char c[], int n) override {
    const std::size_t end = m_pos + std::size_t(n);
    if (end > bytes.size()) bytes.resize(end);
    std::memcpy(bytes.data() + m_pos, c, std::size_t(n));
    m_pos = end;
  }
  std::uint64_t tellp() override { return m_pos; }
  void seekp(std::uint64_t pos) override { m_pos = std::size_t(pos); }

  std::vector<unsigned char> bytes;

 private:
  std::size_t m_pos = 0;
};

// Reads from the bytes image_io has already read (and sniffed). A read past the end throws, as
// OpenEXR's own file stream does, so a truncated file becomes an error, not a crash.
class MemoryIStream : public Imf::IStream {
 public:
  explicit MemoryIStream(const std::vector<unsigned char>& bytes) : Imf::IStream("memory"), m_bytes(bytes) {}
  bool read(char c[], int n) override {
    if (n < 0 || m_pos > m_bytes.size() || std::size_t(n) > m_bytes.size() - m_pos)
      throw std::runtime_error("unexpected end of file");
    std::memcpy(c, m_bytes.data() + m_pos, std::size_t(n));
    m_pos += std::size_t(n);
    return m_pos < m_bytes.size();
  }
  std::uint64_t tellg() override { return m_pos; }
  void seekg(std::uint64_t pos) override { m_pos = std::size_t(std::min<std::uint64_t>(pos, m_bytes.size() + 1)); }

 private:
  const std::vector<unsigned char>& m_bytes;
  std::size_t m_pos = 0;
};

}  // namespace

bool looksLikeExr(const std::vector<unsigned char>& bytes) {
  return bytes.size() >= 4 && bytes[0] == 0x76 && bytes[1] == 0x2f && bytes[2] == 0x31 && bytes[3] == 0x01;
}

std::vector<unsigned char> encodeExr(const Image& image, const std::string& path) {
  const std::size_t count = image.pixels.size();
  std::vector<float> channel[3];
  for (int c = 0; c < 3; ++c) {
    channel[c].resize(count);
    for (std::size_t i = 0; i < count; ++i) channel[c][i] = static_cast<float>(image.pixels[i][c]);
  }
  try {
    Imf::Header header(image.width, image.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    Imf::FrameBuffer frame;
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
      header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
      frame.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(channel[c].data()), sizeof(float),
                                        sizeof(float) * std::size_t(image.width)));
    }
    MemoryOStream out;
    {
      Imf::OutputFile file(out, header);
      file.setFrameBuffer(frame);
      file.writePixels(image.height);
    }  // the destructor finishes the file (its line offset table)
    return std::move(out.bytes);
  } catch (const std::exception& e) {
    fail(path, std::string("cannot encode EXR: ") + e.what());
  }
}

namespace {

// OpenEXR allocates an attribute at the size the file gives it before reading it (a 40-byte file
// claiming 1.6 GB did, found by fuzzing), so the header is walked first as OpenEXR walks it: a
// list of (name, type name, 32-bit size, value) ended by an empty name (a multi-part file has
// several, ended by one more), each value read by its type, fixed-size types at their own size
// whatever the file claims, a channel list up to its empty name, the rest at the claimed size.
void checkExrHeaderSizes(const std::vector<unsigned char>& bytes, const std::string& path) {
  auto damaged = [&](const std::string& why) { fail(path, "cannot decode EXR: " + why); };
  if (bytes.size() < 8) damaged("the file ends inside its header");
  const bool multipart = (bytes[5] & 0x10) != 0;
  // Names as OpenEXR reads them: at most 32 bytes (256 with the long-names flag) up to a NUL.
  const std::size_t maxName = (bytes[5] & 0x04) != 0 ? 256 : 32;
  std::size_t pos = 8;
  auto need = [&](std::size_t n) {
    if (n > bytes.size() - pos)
      damaged("a header attribute claims " + std::to_string(n) + " bytes, more than the " +
              std::to_string(bytes.size() - pos) + " left in the file");
  };
  auto name = [&]() {
    const std::size_t start = pos;
    for (;;) {
      need(1);
      if (bytes[pos++] == 0) return std::string(bytes.begin() + long(start), bytes.begin() + long(pos - 1));
      if (pos - start == maxName) return std::string(bytes.begin() + long(start), bytes.begin() + long(pos));
    }
  };
  static const std::map<std::string, std::size_t> kFixed = {
      {"box2i", 16},   {"box2f", 16},      {"v2i", 8},       {"v2f", 8},      {"v2d", 16},
      {"v3i", 12},     {"v3f", 12},        {"v3d", 24},      {"float", 4},    {"int", 4},
      {"double", 8},   {"compression", 1}, {"lineOrder", 1}, {"envmap", 1},   {"deepImageState", 1},
      {"rational", 8}, {"timecode", 8},    {"keycode", 28},  {"tiledesc", 9}, {"chromaticities", 32},
      {"m33f", 36},    {"m33d", 72},       {"m44f", 64},     {"m44d", 128}};
  for (;;) {
    std::size_t attributes = 0;
    while (!name().empty()) {
      const std::string type = name();
      need(4);
      const std::uint32_t size = std::uint32_t(bytes[pos]) | std::uint32_t(bytes[pos + 1]) << 8 |
                                 std::uint32_t(bytes[pos + 2]) << 16 | std::uint32_t(bytes[pos + 3]) << 24;
      pos += 4;
      const auto fixed = kFixed.find(type);
      if (fixed != kFixed.end()) {
        need(fixed->second);
        pos += fixed->second;
      } else if (type == "preview") {
        // Its width and height, then 4 bytes a pixel: OpenEXR allocates by those, not the size.
        need(8);
        const std::uint64_t w = std::uint64_t(bytes[pos]) | std::uint64_t(bytes[pos + 1]) << 8 |
                                std::uint64_t(bytes[pos + 2]) << 16 | std::uint64_t(bytes[pos + 3]) << 24;
        const std::uint64_t h = std::uint64_t(bytes[pos + 4]) | std::uint64_t(bytes[pos + 5]) << 8 |
                                std::uint64_t(bytes[pos + 6]) << 16 | std::uint64_t(bytes[pos + 7]) << 24;
        pos += 8;
        // Saturated, so that a product past 64 bits still reads as too large.
        const std::uint64_t previewBytes = h != 0 && w > (std::uint64_t(1) << 40) / h ? UINT64_MAX : 4 * w * h;
        need(std::size_t(std::min<std::uint64_t>(previewBytes, bytes.size() + 1)));
        pos += std::size_t(previewBytes);
      } else if (type == "chlist") {
        while (!name().empty()) {
          need(16);
          pos += 16;
        }
      } else {
        need(size);
        pos += size;
      }
      ++attributes;
    }
    if (!multipart || attributes == 0) return;
  }
}

}  // namespace

TextureImage decodeExr(const std::vector<unsigned char>& bytes, const std::string& path, std::uint64_t& budgetLeft) {
  // OpenEXR sizes its line-offset table from the header's data window before any check of ours:
  // its own limits make a damaged header an exception instead of a gigabyte allocation.
  static const bool kLimited = [] {
    Imf::Header::setMaxImageSize(1 << 16, 1 << 16);
    Imf::Header::setMaxTileSize(1 << 12, 1 << 12);
    return true;
  }();
  (void)kLimited;
  checkExrHeaderSizes(bytes, path);
  MemoryIStream in(bytes);
  std::unique_ptr<Imf::InputFile> file;
  try {
    file = std::make_unique<Imf::InputFile>(in);
  } catch (const std::exception& e) {
    fail(path, std::string("cannot decode EXR: ") + e.what());
  }
  const Imath::Box2i window = file->header().dataWindow();
  const std::int64_t w = std::int64_t(window.max.x) - window.min.x + 1;
  const std::int64_t h = std::int64_t(window.max.y) - window.min.y + 1;
  if (!imageSizeAllowed(w, h)) fail(path, "EXR data window is empty or too large");
  const Imf::ChannelList& channels = file->header().channels();
  const bool rgb = channels.findChannel("R") || channels.findChannel("G") || channels.findChannel("B");
  const bool grey = !rgb && channels.findChannel("Y");
  if (!rgb && !grey) fail(path, "EXR has none of the channels R, G, B or Y");

  takeTextureBytes(TextureImage::bytesFor(w, h, 4), budgetLeft, path);
  // One interleaved buffer, each channel a slice of it three floats apart.
  std::vector<float> texels(std::size_t(w * h) * 3, 0.0f);
  try {
    Imf::FrameBuffer frame;
    const char* names[3] = {"R", "G", "B"};
    // Slice::Make puts the data window's corner at the start of the buffer, whatever its
    // origin. A channel the file lacks keeps the fill value, 0.
    for (int c = 0; c < (grey ? 1 : 3); ++c)
      frame.insert(grey ? "Y" : names[c], Imf::Slice::Make(Imf::FLOAT, texels.data() + c, window, 3 * sizeof(float),
                                                           std::size_t(w) * 3 * sizeof(float)));
    file->setFrameBuffer(frame);
    file->readPixels(window.min.y, window.max.y);
  } catch (const std::exception& e) {
    fail(path, std::string("cannot decode EXR: ") + e.what());
  }
  if (grey)
    for (std::size_t i = 0; i < texels.size(); i += 3) texels[i + 1] = texels[i + 2] = texels[i];
  return TextureImage::fromFloats(int(w), int(h), std::move(texels));
}

}  // namespace raygrid
