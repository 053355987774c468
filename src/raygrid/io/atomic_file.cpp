#include "raygrid/io/atomic_file.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace raygrid {
namespace {

// The process's umask, read without changing it (umask(2) can only swap it, which would race with
// other threads creating files): Linux reports it in /proc/self/status.
mode_t currentUmask() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("Umask:", 0) == 0) return mode_t(std::strtoul(line.c_str() + 6, nullptr, 8));
  return 022;
}

}  // namespace

void writeFileAtomically(const std::string& path, std::string_view bytes, const std::string& what) {
  auto fail = [&](const std::string& why) { throw std::runtime_error(what + ": " + why); };
  // A random name created with O_CREAT | O_EXCL (mkstemp): nothing planted at a predictable name,
  // a symlink least of all, is ever opened or followed.
  std::string tmp = path + ".tmp.XXXXXX";
  const int fd = ::mkostemp(tmp.data(), O_CLOEXEC);
  if (fd < 0) fail("cannot create a temporary file beside it: " + std::string(std::strerror(errno)));
  auto discard = [&](const std::string& why) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    fail(why);
  };
  // mkstemp makes the file private (0600); an output gets the permissions a new file would.
  if (::fchmod(fd, 0666 & ~currentUmask()) != 0) {
    const int err = errno;
    ::close(fd);
    discard("cannot set the temporary file's permissions: " + std::string(std::strerror(err)));
  }
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      discard(std::string("write failed: ") + std::strerror(err));
    }
    done += std::size_t(n);
  }
  if (::close(fd) != 0) discard(std::string("write failed: ") + std::strerror(errno));
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) discard("cannot rename temporary file into place: " + ec.message());
}

}  // namespace raygrid
