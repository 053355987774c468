// Reader for Wavefront OBJ meshes with their .mtl materials, through tinyobjloader; faces are
// split by ear clipping, textures (map_Kd) loaded beside the .mtl. See docs/formats.md.
#pragma once

#include <string>

#include "raygrid/scene/scene_desc.h"

namespace raygrid {

// Reads path and the .mtl files it names (looked up in the .obj's folder). OBJ has no camera
// or lights: the result has hasCamera = false and no lights, so the front end frames the box.
// Throws SceneError (located at the line tinyobjloader names, when it names one) for malformed
// input and std::runtime_error when the file cannot be opened. A missing .mtl or texture is a
// warning: the faces keep the default material or go untextured.
SceneDesc readObjFile(const std::string& path);

}  // namespace raygrid
