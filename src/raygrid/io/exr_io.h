// OpenEXR encoding and decoding in memory, for image_io: renders as linear 32-bit float RGB, and
// textures from any RGB or luminance EXR. Private to the io layer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "raygrid/scene/image.h"
#include "raygrid/scene/texture_image.h"

namespace raygrid {

// The first four bytes of every OpenEXR file.
bool looksLikeExr(const std::vector<unsigned char>& bytes);

// The image as an EXR file's bytes: channels R, G, B as 32-bit floats (each value rounded to
// float, unclamped), ZIP compression (lossless), rows top to bottom. Throws std::runtime_error
// naming `path` if OpenEXR refuses.
std::vector<unsigned char> encodeExr(const Image& image, const std::string& path);

// An EXR file's data window as float texels: R, G and B (a missing one reads 0), or Y alone as
// grey, whatever their pixel type (half, float or uint); the texels are taken from budgetLeft
// before they are allocated. Throws std::runtime_error naming `path` for a file OpenEXR cannot
// read, one with none of those channels, or one over the budget.
TextureImage decodeExr(const std::vector<unsigned char>& bytes, const std::string& path, std::uint64_t& budgetLeft);

}  // namespace raygrid
