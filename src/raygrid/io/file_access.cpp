#include "raygrid/io/file_access.h"

#include <fmt/format.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace raygrid {
namespace {

std::mutex g_foldersMutex;
std::vector<std::string> g_folders;  // canonical, each ending in '/'

const char* kindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a fifo";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// The path the kernel opened, every symlink resolved: what the restriction judges, so that a link
// swapped between a check and the open cannot slip through.
std::string openedPath(int fd) {
  char buf[PATH_MAX];
  const std::string proc = "/proc/self/fd/" + std::to_string(fd);
  const ssize_t n = ::readlink(proc.c_str(), buf, sizeof buf - 1);
  if (n <= 0) return {};
  return std::string(buf, std::size_t(n));
}

bool insideReadableFolders(const std::string& resolved) {
  std::lock_guard lock(g_foldersMutex);
  if (g_folders.empty()) return true;
  for (const std::string& folder : g_folders)
    if (resolved.compare(0, folder.size(), folder) == 0) return true;
  return false;
}

}  // namespace

void setReadableFolders(const std::vector<std::string>& folders) {
  std::vector<std::string> canonical;
  for (const std::string& folder : folders) {
    char* real = ::realpath(folder.c_str(), nullptr);
    struct stat st {};
    if (!real || ::stat(real, &st) != 0 || !S_ISDIR(st.st_mode)) {
      std::free(real);
      throw std::runtime_error(fmt::format("--restrict-paths: '{}' is not a folder", folder));
    }
    std::string c(real);
    std::free(real);
    if (c.back() != '/') c += '/';
    canonical.push_back(std::move(c));
  }
  std::lock_guard lock(g_foldersMutex);
  g_folders = std::move(canonical);
}

std::vector<std::string> splitFolderList(const std::string& list) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= list.size()) {
    std::size_t comma = list.find(',', start);
    if (comma == std::string::npos) comma = list.size();
    if (comma > start) out.push_back(list.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

RegularFile::RegularFile(const std::string& path, const char* what) : m_path(path), m_what(what) {
  auto fail = [&](const std::string& why) {
    if (m_fd >= 0) ::close(m_fd);
    m_fd = -1;
    throw FileAccessError(fmt::format("cannot open {} '{}': {}", m_what, m_path, why), why);
  };
  // Non-blocking, so that opening a fifo returns at once instead of waiting for a writer.
  m_fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (m_fd < 0) fail(errno == ENOENT ? std::string("no such file") : std::string(std::strerror(errno)));
  struct stat st {};
  if (::fstat(m_fd, &st) != 0) fail(std::strerror(errno));
  if (!S_ISREG(st.st_mode)) fail(fmt::format("it is {}, not a regular file", kindOf(st.st_mode)));
  if (!insideReadableFolders(openedPath(m_fd))) fail("outside the folders --restrict-paths allows");
  const int flags = ::fcntl(m_fd, F_GETFL);
  if (flags >= 0) ::fcntl(m_fd, F_SETFL, flags & ~O_NONBLOCK);
  m_size = std::uint64_t(st.st_size);
}

RegularFile::~RegularFile() {
  if (m_fd >= 0) ::close(m_fd);
}

int RegularFile::release() {
  const int fd = m_fd;
  m_fd = -1;
  return fd;
}

std::string RegularFile::readAll(std::uint64_t maxBytes) {
  if (m_size > maxBytes)
    throw FileAccessError(fmt::format("cannot read {} '{}': {} bytes, more than the {} a {} may have", m_what, m_path,
                                      m_size, maxBytes, m_what),
                          fmt::format("{} bytes, more than the {} a {} may have", m_size, maxBytes, m_what));
  std::string out;
  out.resize(std::size_t(m_size));
  std::size_t got = 0;
  // A file that grows while it is read is read as far as it was when opened.
  while (got < out.size()) {
    const ssize_t n = ::read(m_fd, out.data() + got, out.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string why = std::string("read error: ") + std::strerror(errno);
      throw FileAccessError(fmt::format("cannot read {} '{}': {}", m_what, m_path, why), why);
    }
    if (n == 0) break;
    got += std::size_t(n);
  }
  out.resize(got);
  return out;
}

std::string readRegularFile(const std::string& path, const char* what, std::uint64_t maxBytes) {
  RegularFile file(path, what);
  return file.readAll(maxBytes);
}

}  // namespace raygrid
