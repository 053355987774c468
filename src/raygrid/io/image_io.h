// Reading textures (BMP, PNG, JPEG, TGA through stb_image; EXR through OpenEXR; Netpbm and PFM by
// our own readers) and writing renders (PNG, PPM, PFM, EXR by extension), always through a
// temporary file renamed into place.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "raygrid/scene/image.h"
#include "raygrid/scene/texture_image.h"

namespace raygrid {

// The most pixels an image read may have, in every format: more than any texture or render
// raygrid makes, few enough that a corrupt header cannot make a reader ask for more memory than
// the machine has.
constexpr std::int64_t kMaxImagePixels = std::int64_t(1) << 28;
constexpr bool imageSizeAllowed(std::int64_t w, std::int64_t h) { return w > 0 && h > 0 && w <= kMaxImagePixels / h; }

// What the textures of one scene may take together, in the precision they are kept in (3 bytes
// a texel for 8-bit files, 6 for 16-bit, 12 for float).
constexpr std::uint64_t kTextureBudgetBytes = std::uint64_t(1) << 30;
// A compressed image (PNG, JPEG, TGA, RLE BMP) whose header claims more texel bytes than this
// many times its file's size is refused as damaged before it is decoded: deflate, the best of
// them, packs at most about 1032 to 1.
constexpr std::uint64_t kMaxCompressionRatio = 2048;

// Loads an image as a texture, its texels kept as the file holds them: 8- and 16-bit formats
// scale to [0, 1] (values / 255, / 65535 or / maxval, as written; no gamma), PFM and EXR are
// floats as stored (unclamped). The file must be a regular file (file_access.h). Before it
// allocates, the payload its header describes is checked against the file's size and its texels
// against budgetLeft, which they are then taken from. Throws std::runtime_error naming the path
// and the reason.
TextureImage loadTexture(const std::string& path, std::uint64_t& budgetLeft);

// Takes bytes from budgetLeft, or throws std::runtime_error naming path when they are not left.
void takeTextureBytes(std::uint64_t bytes, std::uint64_t& budgetLeft, const std::string& path);

// The same for an image file's bytes already in memory (a texture embedded in a .glb); path
// only names it in messages.
TextureImage decodeTexture(const std::vector<unsigned char>& bytes, const std::string& path, std::uint64_t& budgetLeft);

// The same image as linear Colors (no budget but kMaxImagePixels).
Image loadImage(const std::string& path);

struct ImageWriteOptions {
  bool srgb = false;  // encode 8-bit output with the sRGB curve instead of writing values as is
};

// Writes by the extension of path: .png (8-bit, clamped), .ppm (binary P6, 8-bit), .pfm and .exr
// (linear 32-bit float, exact to float; EXR with lossless ZIP compression). Writes to a temporary file beside path and
// renames it, so an existing file is never clobbered by a failure. Throws std::runtime_error on an unknown extension or
// I/O error.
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
