// Reader for triangle meshes through assimp: PLY (ASCII and binary, triangle strips included),
// glTF 2.0 (.gltf with its buffers, .glb) and STL. See docs/formats.md.
#pragma once

#include <cstdint>
#include <string>

#include "raygrid/scene/scene_desc.h"

namespace raygrid {

// Whether readMeshFile reads this path, by its extension (case-insensitive).
bool isMeshFile(const std::string& path);

// Reads path into world-space triangles (a glTF node hierarchy is applied), their materials and
// the textures those name (files beside the mesh, or images embedded in a .glb). Meshes have no
// camera or lights. Throws SceneError naming the file (and the line, for ASCII PLY index
// lists) for malformed input or a missing file.
// Textures take their texels from *textureBudgetLeft when given (a scene's budget shared by
// every file it includes), else from a budget of their own (kTextureBudgetBytes).
SceneDesc readMeshFile(const std::string& path, std::uint64_t* textureBudgetLeft = nullptr);

}  // namespace raygrid
