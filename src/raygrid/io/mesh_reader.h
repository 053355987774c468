// Reader for triangle meshes through assimp: PLY (ASCII and binary, triangle strips included),
// glTF 2.0 (.gltf with its buffers, .glb) and STL. See docs/formats.md.
#pragma once

#include <string>

#include "raygrid/scene/scene_desc.h"

namespace raygrid {

// Whether readMeshFile reads this path, by its extension (case-insensitive).
bool isMeshFile(const std::string& path);

// Reads path into world-space triangles (a glTF node hierarchy is applied), their materials and
// the textures those name (files beside the mesh, or images embedded in a .glb). Meshes have no
// camera or lights. Throws SceneError naming the file (and the line, for ASCII PLY index
// lists) for malformed input or a missing file.
SceneDesc readMeshFile(const std::string& path);

}  // namespace raygrid
