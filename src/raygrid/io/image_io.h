// Reading textures (BMP, PNG, JPEG, TGA through stb_image; EXR through OpenEXR; Netpbm and PFM by
// our own readers) and writing renders (PNG, PPM, PFM, EXR by extension), always through a
// temporary file renamed into place.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "raygrid/scene/image.h"

namespace raygrid {

// The most pixels an image read may have, in every format: more than any texture or render
// raygrid makes, few enough that a corrupt header cannot make a reader ask for more memory than
// the machine has (an image is 24 bytes a pixel once loaded).
constexpr std::int64_t kMaxImagePixels = std::int64_t(1) << 28;
constexpr bool imageSizeAllowed(std::int64_t w, std::int64_t h) {
  return w > 0 && h > 0 && w <= kMaxImagePixels / h;
}

// Loads an image as linear values: 8- and 16-bit formats in [0, 1] (values / 255 or / 65535, as
// written; no gamma), PFM and EXR as stored (unclamped floats).
// Throws std::runtime_error naming the path and the reason.
Image loadImage(const std::string& path);
// The same for an image file's bytes already in memory (a texture embedded in a .glb); path
// only names it in messages.
Image decodeImage(const std::vector<unsigned char>& bytes, const std::string& path);

struct ImageWriteOptions {
  bool srgb = false;  // encode 8-bit output with the sRGB curve instead of writing values as is
};

// Writes by the extension of path: .png (8-bit, clamped), .ppm (binary P6, 8-bit), .pfm and .exr
// (linear 32-bit float, exact to float; EXR with lossless ZIP compression). Writes to a temporary file beside path and renames it, so an existing file is
// never clobbered by a failure. Throws std::runtime_error on an unknown extension or I/O error.
void saveImage(const Image& image, const std::string& path, const ImageWriteOptions& options = {});

// Throws what saveImage would throw for an unsupported extension or a missing folder, so that a
// command can refuse a bad output path before spending time on a render.
void checkOutputPath(const std::string& path);

// True for the 8-bit formats (.png, .ppm), the outputs that are tone mapped, false for the float
// ones (.pfm, .exr) and the rest.
bool isEightBitImagePath(const std::string& path);

// Reads a PFM written by saveImage (for tests and regression references).
Image loadPfm(const std::string& path);

}  // namespace raygrid
