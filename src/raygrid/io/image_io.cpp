#include "raygrid/io/image_io.h"

#include "raygrid/io/atomic_file.h"
#include "raygrid/io/exr_io.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace raygrid {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw std::runtime_error("image '" + path + "': " + why);
}

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

std::vector<unsigned char> readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot open: ") + std::strerror(errno));
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) fail(path, "read error");
  return bytes;
}

// Netpbm headers and the ASCII formats: whitespace-separated decimal fields with '#' comments
// running to the end of a line.
class PnmScanner {
 public:
  PnmScanner(const std::vector<unsigned char>& bytes, const std::string& path) : m_bytes(bytes), m_path(path) {}

  long next(const char* what) {
    skipSpaceAndComments();
    if (m_pos >= m_bytes.size() || !std::isdigit(m_bytes[m_pos]))
      fail(m_path, std::string("malformed PNM: expected ") + what);
    long value = 0;
    while (m_pos < m_bytes.size() && std::isdigit(m_bytes[m_pos])) {
      value = value * 10 + (m_bytes[m_pos++] - '0');
      if (value > 1'000'000'000L) fail(m_path, std::string("malformed PNM: ") + what + " out of range");
    }
    return value;
  }

  std::size_t position() const { return m_pos; }

 private:
  void skipSpaceAndComments() {
    while (m_pos < m_bytes.size()) {
      if (std::isspace(m_bytes[m_pos])) {
        ++m_pos;
      } else if (m_bytes[m_pos] == '#') {
        while (m_pos < m_bytes.size() && m_bytes[m_pos] != '\n') ++m_pos;
      } else {
        break;
      }
    }
  }

  const std::vector<unsigned char>& m_bytes;
  const std::string& m_path;
  std::size_t m_pos = 2;  // after the magic number
};

// Netpbm is read here rather than by stb_image: stb reads no ASCII (P2/P3), and this Debian
// version byte-swaps 16-bit samples (Netpbm stores the most significant byte first).
Image loadPnm(const std::vector<unsigned char>& bytes, const std::string& path) {
  const char kind = char(bytes[1]);
  const bool rgb = kind == '3' || kind == '6';
  const bool ascii = kind == '2' || kind == '3';
  PnmScanner scan(bytes, path);
  const long w = scan.next("width"), h = scan.next("height"), maxval = scan.next("maxval");
  if (!imageSizeAllowed(w, h)) fail(path, "malformed PNM: bad size");
  if (maxval <= 0 || maxval > 65535) fail(path, "malformed PNM: maxval must be in 1..65535");
  Image image(static_cast<int>(w), static_cast<int>(h));
  const double inv = 1.0 / double(maxval);
  const int channels = rgb ? 3 : 1;

  std::size_t pos = scan.position() + 1;  // one whitespace byte ends the header
  const std::size_t sampleBytes = maxval > 255 ? 2 : 1;
  if (!ascii && bytes.size() < pos + image.pixels.size() * channels * sampleBytes) fail(path, "truncated PNM data");
  auto sample = [&]() -> double {
    long v = 0;
    if (ascii) {
      v = scan.next("a sample");
    } else if (sampleBytes == 2) {
      v = (long(bytes[pos]) << 8) | bytes[pos + 1];
      pos += 2;
    } else {
      v = bytes[pos++];
    }
    return double(std::min(v, maxval)) * inv;
  };
  for (auto& px : image.pixels) {
    if (rgb) {
      const double r = sample(), g = sample();
      px = Color(r, g, sample());
    } else {
      px = Color(sample());
    }
  }
  return image;
}

template <typename T>
Image fromInterleaved(const T* data, int w, int h, double scale) {
  Image image(w, h);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = Color(data[3 * i], data[3 * i + 1], data[3 * i + 2]) * scale;
  return image;
}

double srgbEncode(double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055; }

// 8-bit RGB rows, top row first; NaN becomes 0 so that a broken pixel cannot poison the file.
std::vector<unsigned char> toBytes(const Image& image, bool srgb) {
  std::vector<unsigned char> out(image.pixels.size() * 3);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      double v = image.pixels[i][c];
      if (!(v > 0)) v = 0;  // also catches NaN
      v = std::min(v, 1.0);
      if (srgb) v = srgbEncode(v);
      out[3 * i + c] = static_cast<unsigned char>(std::lround(v * 255.0));
    }
  }
  return out;
}

void appendToVector(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<unsigned char>*>(context);
  const auto* bytes = static_cast<const unsigned char*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

std::vector<unsigned char> encodePng(const Image& image, bool srgb, const std::string& path) {
  const std::vector<unsigned char> pixels = toBytes(image, srgb);
  std::vector<unsigned char> out;
  if (!stbi_write_png_to_func(appendToVector, &out, image.width, image.height, 3, pixels.data(), image.width * 3))
    fail(path, "PNG encoding failed");
  return out;
}

std::vector<unsigned char> encodePpm(const Image& image, bool srgb) {
  const std::string header = "P6\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n255\n";
  std::vector<unsigned char> out(header.begin(), header.end());
  const std::vector<unsigned char> pixels = toBytes(image, srgb);
  out.insert(out.end(), pixels.begin(), pixels.end());
  return out;
}

void putFloatLittleEndian(std::vector<unsigned char>& out, float f) {
  std::uint32_t bits = std::bit_cast<std::uint32_t>(f);
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(bits >> (8 * i)));
}

// PFM stores rows bottom to top; the negative scale says little-endian.
std::vector<unsigned char> encodePfm(const Image& image) {
  const std::string header = "PF\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n-1\n";
  std::vector<unsigned char> out(header.begin(), header.end());
  out.reserve(out.size() + image.pixels.size() * 12);
  for (int y = image.height - 1; y >= 0; --y)
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < 3; ++c) putFloatLittleEndian(out, static_cast<float>(image.at(x, y)[c]));
  return out;
}

void writeAtomically(const std::string& path, const std::vector<unsigned char>& bytes) {
  writeFileAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
                      "image '" + path + "'");
}

std::uint32_t littleEndian(const std::vector<unsigned char>& b, std::size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= std::uint32_t(b[at + i]) << (8 * i);
  return v;
}

// stb_image reads an uncompressed BMP cut short as if zeros followed: a truncated file would load
// as a texture with a black band. Its pixel array's length is known from the header, so check it.
void checkBmpLength(const std::vector<unsigned char>& b, const std::string& path) {
  if (b.size() < 26 || b[0] != 'B' || b[1] != 'M') return;
  const std::uint32_t offset = littleEndian(b, 10, 4), header = littleEndian(b, 14, 4);
  std::int64_t w = 0, h = 0, bpp = 0, compression = 0;
  if (header == 12) {  // OS/2 core header: 16-bit sizes, never compressed
    w = littleEndian(b, 18, 2);
    h = littleEndian(b, 20, 2);
    bpp = littleEndian(b, 24, 2);
  } else if (header >= 40 && b.size() >= 34) {
    w = std::int32_t(littleEndian(b, 18, 4));
    h = std::int32_t(littleEndian(b, 22, 4));
    bpp = littleEndian(b, 28, 2);
    compression = littleEndian(b, 30, 4);
  } else {
    return;  // stb_image judges the rest
  }
  // Only uncompressed layouts (BI_RGB, BI_BITFIELDS, BI_ALPHABITFIELDS) have a length to check.
  if (compression != 0 && compression != 3 && compression != 6) return;
  if (!imageSizeAllowed(std::abs(w), std::abs(h)) || bpp <= 0 || bpp > 32) return;
  const std::int64_t stride = (bpp * std::abs(w) + 31) / 32 * 4;
  const std::int64_t needed = std::int64_t(offset) + stride * std::abs(h);
  if (std::int64_t(b.size()) < needed)
    fail(path, "truncated BMP: its " + std::to_string(std::abs(w)) + "x" + std::to_string(std::abs(h)) +
                   " pixels need " + std::to_string(needed) + " bytes, the file has " + std::to_string(b.size()));
}

}  // namespace

Image loadImage(const std::string& path) { return decodeImage(readAll(path), path); }

Image decodeImage(const std::vector<unsigned char>& bytes, const std::string& path) {
  if (bytes.size() >= 2 && bytes[0] == 'P' && bytes[1] >= '2' && bytes[1] <= '6' && bytes[1] != '4')
    return loadPnm(bytes, path);
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == 'F' || bytes[1] == 'f')) return loadPfm(path);
  if (looksLikeExr(bytes)) return decodeExr(bytes, path);
  if (bytes.size() > size_t(INT32_MAX)) fail(path, "file too large");

  const auto* data = bytes.data();
  const int size = static_cast<int>(bytes.size());
  int w = 0, h = 0, channels = 0;
  // The size first: stb_image allocates what a header says before it reads the pixels.
  if (stbi_info_from_memory(data, size, &w, &h, &channels) && !imageSizeAllowed(w, h))
    fail(path, "the header says " + std::to_string(w) + "x" + std::to_string(h) + " pixels, more than " +
                   std::to_string(kMaxImagePixels) + " (a corrupt header?)");
  checkBmpLength(bytes, path);
  // 16-bit PNG and PNM keep their precision; everything else arrives as 8 bits.
  if (stbi_is_16_bit_from_memory(data, size)) {
    stbi_us* pixels = stbi_load_16_from_memory(data, size, &w, &h, &channels, 3);
    if (!pixels) fail(path, std::string("cannot decode: ") + stbi_failure_reason());
    Image image = fromInterleaved(pixels, w, h, 1.0 / 65535.0);
    stbi_image_free(pixels);
    return image;
  }
  stbi_uc* pixels = stbi_load_from_memory(data, size, &w, &h, &channels, 3);
  if (!pixels) fail(path, std::string("cannot decode: ") + stbi_failure_reason());
  Image image = fromInterleaved(pixels, w, h, 1.0 / 255.0);
  stbi_image_free(pixels);
  return image;
}

void checkOutputPath(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext != ".png" && ext != ".ppm" && ext != ".pfm" && ext != ".exr")
    fail(path, "unknown output extension '" + ext + "' (supported: .png, .ppm, .pfm, .exr)");
  const auto folder = std::filesystem::path(path).parent_path();
  if (!folder.empty() && !std::filesystem::is_directory(folder))
    fail(path, "the folder '" + folder.string() + "' does not exist");
}

bool isEightBitImagePath(const std::string& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".png" || ext == ".ppm";
}

void saveImage(const Image& image, const std::string& path, const ImageWriteOptions& options) {
  checkOutputPath(path);
  const std::string ext = lowerExtension(path);
  if (image.empty() || image.pixels.size() != std::size_t(image.width) * std::size_t(image.height))
    fail(path, "image is empty or its pixel count does not match its size");

  std::vector<unsigned char> bytes;
  if (ext == ".png")
    bytes = encodePng(image, options.srgb, path);
  else if (ext == ".ppm")
    bytes = encodePpm(image, options.srgb);
  else if (ext == ".pfm")
    bytes = encodePfm(image);
  else
    bytes = encodeExr(image, path);
  writeAtomically(path, bytes);
}

Image loadPfm(const std::string& path) {
  const std::vector<unsigned char> bytes = readAll(path);
  if (bytes.size() < 3 || bytes[0] != 'P' || (bytes[1] != 'F' && bytes[1] != 'f'))
    fail(path, "not a PFM file (expected 'PF' or 'Pf')");
  const int channels = bytes[1] == 'F' ? 3 : 1;

  // Header: magic, width, height, scale, each ended by whitespace; one whitespace byte before data.
  std::size_t pos = 2;
  auto field = [&](const char* what) {
    while (pos < bytes.size() && std::isspace(bytes[pos])) ++pos;
    const std::size_t start = pos;
    while (pos < bytes.size() && !std::isspace(bytes[pos])) ++pos;
    if (start == pos) fail(path, std::string("malformed PFM header: expected ") + what);
    return std::string(bytes.begin() + long(start), bytes.begin() + long(pos));
  };
  int w = 0, h = 0;
  double scale = 0;
  try {
    w = std::stoi(field("width"));
    h = std::stoi(field("height"));
    scale = std::stod(field("scale"));
  } catch (const std::logic_error&) {
    fail(path, "malformed PFM header: a field is not a number");
  }
  ++pos;  // the single whitespace byte that ends the header
  if (!imageSizeAllowed(w, h) || scale == 0) fail(path, "malformed PFM header: bad size or zero scale");
  const std::size_t count = std::size_t(w) * std::size_t(h) * std::size_t(channels);
  if (bytes.size() < pos + count * 4) fail(path, "truncated PFM data");

  const bool littleEndian = scale < 0;
  Image image(w, h);
  const unsigned char* p = bytes.data() + pos;
  auto readFloat = [&]() {
    std::uint32_t bits = 0;
    for (int i = 0; i < 4; ++i) {
      const std::uint32_t b = p[littleEndian ? i : 3 - i];
      bits |= b << (8 * i);
    }
    p += 4;
    return double(std::bit_cast<float>(bits));
  };
  for (int y = h - 1; y >= 0; --y) {
    for (int x = 0; x < w; ++x) {
      if (channels == 3) {
        const double r = readFloat(), g = readFloat(), b = readFloat();
        image.at(x, y) = Color(r, g, b);
      } else {
        image.at(x, y) = Color(readFloat());
      }
    }
  }
  return image;
}

}  // namespace raygrid
