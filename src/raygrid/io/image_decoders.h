// The texture decoders one by one, from bytes in memory, for loadTexture and the fuzzers: each
// checks its header against the bytes it has and takes its texels from budgetLeft before it
// allocates them. Throw std::runtime_error naming path. Private to the io layer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "raygrid/scene/texture_image.h"

namespace raygrid {

// Netpbm P2, P3, P5, P6 (raygrid's own reader).
TextureImage decodePnm(const std::vector<unsigned char>& bytes, const std::string& path, std::uint64_t& budgetLeft);
// PFM, colour or grey, either byte order.
TextureImage decodePfm(const std::vector<unsigned char>& bytes, const std::string& path, std::uint64_t& budgetLeft);
// PNG, BMP, JPEG, TGA through stb_image.
TextureImage decodeStbImage(const std::vector<unsigned char>& bytes, const std::string& path,
                            std::uint64_t& budgetLeft);
// Any of them (and OpenEXR, exr_io.h), told by the first bytes.
TextureImage decodeTexture(const std::vector<unsigned char>& bytes, const std::string& path, std::uint64_t& budgetLeft);

}  // namespace raygrid
