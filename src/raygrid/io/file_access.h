// Opening the files a scene names: regular files only, and only inside the folders the user
// allows, so that a hostile scene cannot block on a fifo, read /dev/zero or quote /etc/passwd.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace raygrid {

// What a scene may read: an empty list allows every file; otherwise a file must resolve (after
// every symlink) inside one of the folders. Process-wide, as `--restrict-paths` sets it for every
// reader at once. Throws std::runtime_error when a folder does not exist.
void setReadableFolders(const std::vector<std::string>& folders);
// "DIR[,DIR...]" as the option spells it; empty names are dropped.
std::vector<std::string> splitFolderList(const std::string& list);

// Why a file may not be read: the message names the file and the reason but never its contents.
class FileAccessError : public std::runtime_error {
 public:
  FileAccessError(const std::string& message, std::string reason)
      : std::runtime_error(message), m_reason(std::move(reason)) {}
  // The reason alone ("no such file", "it is a fifo, not a regular file"), for a caller that
  // names the file its own way.
  const std::string& reason() const { return m_reason; }

 private:
  std::string m_reason;
};

// An open, readable regular file; closes itself.
class RegularFile {
 public:
  // Opens path for reading; throws FileAccessError ("cannot open <what> '<path>': <reason>") when it
  // is missing, not a regular file (a fifo, a device, a folder) or outside the readable folders.
  RegularFile(const std::string& path, const char* what);
  ~RegularFile();
  RegularFile(const RegularFile&) = delete;
  RegularFile& operator=(const RegularFile&) = delete;

  int fd() const { return m_fd; }
  std::uint64_t size() const { return m_size; }  // at the time of opening
  // Hands the descriptor over (to fdopen); the object no longer closes it.
  int release();
  // Reads everything from the current position; throws FileAccessError past maxBytes.
  std::string readAll(std::uint64_t maxBytes);

 private:
  std::string m_path;
  std::string m_what;
  int m_fd = -1;
  std::uint64_t m_size = 0;
};

// The whole of a regular file (see RegularFile), refused past maxBytes.
std::string readRegularFile(const std::string& path, const char* what, std::uint64_t maxBytes = std::uint64_t(1) << 40);

}  // namespace raygrid
