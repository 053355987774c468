#include "raygrid/io/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include <unistd.h>

namespace raygrid {
namespace {

// A name unique within this process and across processes writing into the same folder.
std::filesystem::path temporaryBeside(const std::filesystem::path& target) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = target;
  tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
  return tmp;
}

}  // namespace

void writeFileAtomically(const std::string& path, std::string_view bytes, const std::string& what) {
  auto fail = [&](const std::string& why) { throw std::runtime_error(what + ": " + why); };
  const std::filesystem::path target(path);
  const std::filesystem::path tmp = temporaryBeside(target);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) fail("cannot create temporary file '" + tmp.string() + "': " + std::strerror(errno));
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const int writeErrno = errno;
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    fail(std::string("write failed: ") + std::strerror(written ? errno : writeErrno));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    fail("cannot rename temporary file into place: " + ec.message());
  }
}

}  // namespace raygrid
