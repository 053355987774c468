// Where a reader's bytes come from: a regular file read in chunks, or an .xz archive
// decompressed in process by liblzma, so that .nff.xz and .obj.xz need no xz on the path.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "raygrid/io/file_access.h"

namespace raygrid {

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  // Fills up to n bytes; 0 at the end of input. Throws std::runtime_error on a read or decode error.
  virtual std::size_t read(char* out, std::size_t n) = 0;
};

// True when the name ends in ".xz", in any case.
bool isXzName(const std::string& name);

// The file's bytes as they are, or decompressed when its name ends in .xz. file and path must
// outlive the source.
std::unique_ptr<ByteSource> openByteSource(RegularFile& file, const std::string& path);

// The uncompressed size from an .xz file's last index, or 0 if it cannot be read: only a hint
// for reserving memory (an index may lie). Leaves the file's offset where it was.
std::uint64_t xzUncompressedSize(const RegularFile& file);

// The whole of a regular file, decompressed when its name ends in .xz; refused past maxBytes of
// (uncompressed) content with FileAccessError.
std::string readSceneBytes(const std::string& path, const char* what, std::uint64_t maxBytes = std::uint64_t(1) << 40);

}  // namespace raygrid
