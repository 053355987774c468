// Reader for Wavefront OBJ meshes with their .mtl materials, through tinyobjloader; faces are
// split by ear clipping, textures (map_Kd) loaded beside the .mtl. See docs/formats.md.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "raygrid/scene/scene_desc.h"

namespace raygrid {

// Reads path (decompressed by liblzma when it ends in .xz, as the public meshes come) and the
// .mtl files it names (looked up in the .obj's folder). OBJ has no camera
// or lights: the result has hasCamera = false and no lights, so the front end frames the box.
// Throws SceneError (located at the line tinyobjloader names, when it names one) for malformed
// input (non-finite numbers, binary data included) and std::runtime_error when the file cannot
// be opened. A missing .mtl or texture is a warning: the faces keep the default material or go
// untextured; one that exists but cannot be read (not a regular file, outside the readable
// folders, corrupt) is an error.
// Textures take their texels from *textureBudgetLeft when given (a scene's budget shared by
// every file it includes), else from a budget of their own (kTextureBudgetBytes).
SceneDesc readObjFile(const std::string& path, std::uint64_t* textureBudgetLeft = nullptr);

// The same for text held in memory, read as if it were the file at path. materialLibrary, when
// given, is the text every mtllib line reads instead of a file (for fuzzing).
SceneDesc readObjText(std::string_view text, const std::string& path, const std::string* materialLibrary = nullptr,
                      std::uint64_t* textureBudgetLeft = nullptr);

}  // namespace raygrid
