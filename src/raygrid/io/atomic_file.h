// Writing an output file whole or not at all: the bytes go to a temporary file beside the target,
// which is renamed into place only once it is complete, so a failure never clobbers the old file.
#pragma once

#include <string>
#include <string_view>

namespace raygrid {

// Writes bytes to path through a temporary file in the same folder ("<path>.tmp.XXXXXX", a random
// name created exclusively, mkstemp-style, so that no symlink planted there is followed) and a
// rename. On any failure the temporary file is removed and std::runtime_error is thrown, naming
// what (e.g. "image 'out.png'") and the reason.
void writeFileAtomically(const std::string& path, std::string_view bytes, const std::string& what);

}  // namespace raygrid
