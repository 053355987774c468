#include "raygrid/io/byte_source.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

#include <lzma.h>
#include <unistd.h>

namespace raygrid {
namespace {

constexpr std::size_t kChunkBytes = std::size_t(1) << 20;

class FileSource : public ByteSource {
 public:
  FileSource(RegularFile& file, const std::string& path) : m_file(file), m_path(path) {}
  std::size_t read(char* out, std::size_t n) override {
    for (;;) {
      const ssize_t got = ::read(m_file.fd(), out, n);
      if (got >= 0) return std::size_t(got);
      if (errno != EINTR) throw std::runtime_error("scene '" + m_path + "': read error: " + std::strerror(errno));
    }
  }

 private:
  RegularFile& m_file;
  const std::string& m_path;
};

const char* lzmaMessage(lzma_ret r) {
  switch (r) {
    case LZMA_MEM_ERROR:
      return "out of memory";
    case LZMA_MEMLIMIT_ERROR:
      return "memory limit reached";
    case LZMA_FORMAT_ERROR:
      return "not in the .xz format";
    case LZMA_OPTIONS_ERROR:
      return "unsupported compression options";
    case LZMA_DATA_ERROR:
      return "corrupt data";
    case LZMA_BUF_ERROR:
      return "the archive is truncated";
    default:
      return "decoder error";
  }
}

// liblzma in process: the archive's compressed bytes are read in chunks and decoded into the
// lexer's buffer as it asks for them.
class XzSource : public ByteSource {
 public:
  XzSource(RegularFile& file, const std::string& path) : m_file(file), m_path(path), m_in(kChunkBytes) {
    const lzma_ret r = lzma_stream_decoder(&m_stream, UINT64_MAX, LZMA_CONCATENATED);
    if (r != LZMA_OK) fail(r);
  }
  ~XzSource() override { lzma_end(&m_stream); }

  std::size_t read(char* out, std::size_t n) override {
    if (m_done) return 0;
    m_stream.next_out = reinterpret_cast<std::uint8_t*>(out);
    m_stream.avail_out = n;
    while (m_stream.avail_out == n) {
      if (m_stream.avail_in == 0 && !m_inputEnded) {
        FileSource raw(m_file, m_path);
        const std::size_t got = raw.read(reinterpret_cast<char*>(m_in.data()), m_in.size());
        m_stream.next_in = m_in.data();
        m_stream.avail_in = got;
        m_inputEnded = got == 0;
      }
      const lzma_ret r = lzma_code(&m_stream, m_inputEnded ? LZMA_FINISH : LZMA_RUN);
      if (r == LZMA_STREAM_END) {
        m_done = true;
        break;
      }
      if (r != LZMA_OK) fail(r);
    }
    return n - m_stream.avail_out;
  }

 private:
  [[noreturn]] void fail(lzma_ret r) const {
    throw std::runtime_error(fmt::format("cannot decompress scene '{}': liblzma: {}", m_path, lzmaMessage(r)));
  }

  RegularFile& m_file;
  const std::string& m_path;
  lzma_stream m_stream = LZMA_STREAM_INIT;
  std::vector<std::uint8_t> m_in;
  bool m_inputEnded = false, m_done = false;
};

}  // namespace

std::uint64_t xzUncompressedSize(const RegularFile& file) {
  std::uint8_t footer[LZMA_STREAM_HEADER_SIZE];
  std::uint64_t end = file.size();
  // Stream padding: zero bytes in fours after the last stream.
  for (;;) {
    if (end < 2 * LZMA_STREAM_HEADER_SIZE) return 0;
    if (::pread(file.fd(), footer, sizeof footer, off_t(end - sizeof footer)) != ssize_t(sizeof footer)) return 0;
    if (footer[sizeof footer - 1] != 0) break;
    end -= 4;
  }
  lzma_stream_flags flags;
  if (lzma_stream_footer_decode(&flags, footer) != LZMA_OK) return 0;
  if (flags.backward_size > end - 2 * LZMA_STREAM_HEADER_SIZE || flags.backward_size > (std::uint64_t(1) << 30))
    return 0;
  std::vector<std::uint8_t> index(flags.backward_size);
  const off_t at = off_t(end - LZMA_STREAM_HEADER_SIZE - flags.backward_size);
  if (::pread(file.fd(), index.data(), index.size(), at) != ssize_t(index.size())) return 0;
  lzma_index* decoded = nullptr;
  std::uint64_t memlimit = std::uint64_t(1) << 30;
  std::size_t pos = 0;
  if (lzma_index_buffer_decode(&decoded, &memlimit, nullptr, index.data(), &pos, index.size()) != LZMA_OK) return 0;
  const std::uint64_t size = lzma_index_uncompressed_size(decoded);
  lzma_index_end(decoded, nullptr);
  return size;
}

bool isXzName(const std::string& name) {
  static constexpr std::string_view kSuffix = ".xz";
  if (name.size() < kSuffix.size()) return false;
  return std::equal(kSuffix.rbegin(), kSuffix.rend(), name.rbegin(),
                    [](char a, char b) { return a == std::tolower(static_cast<unsigned char>(b)); });
}

std::unique_ptr<ByteSource> openByteSource(RegularFile& file, const std::string& path) {
  if (isXzName(path)) return std::make_unique<XzSource>(file, path);
  return std::make_unique<FileSource>(file, path);
}

std::string readSceneBytes(const std::string& path, const char* what, std::uint64_t maxBytes) {
  RegularFile file(path, what);
  if (!isXzName(path)) return file.readAll(maxBytes);
  XzSource source(file, path);
  std::string text;
  // The index's size is a hint only: a lying index costs a reallocation, never an overrun.
  const std::uint64_t hint = xzUncompressedSize(file);
  if (hint <= maxBytes && hint <= (std::uint64_t(1) << 32)) text.reserve(std::size_t(hint));
  std::vector<char> chunk(kChunkBytes);
  for (;;) {
    const std::size_t got = source.read(chunk.data(), chunk.size());
    if (got == 0) break;
    if (text.size() + got > maxBytes)
      throw FileAccessError(
          fmt::format("cannot read {} '{}': more than {} bytes once decompressed", what, path, maxBytes),
          "too large once decompressed");
    text.append(chunk.data(), got);
  }
  return text;
}

}  // namespace raygrid
