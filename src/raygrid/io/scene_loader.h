// Loads any supported scene file into a SceneDesc, choosing the reader by extension: .ray, .nff
// and .nff.xz, .obj and .obj.xz, .ply, .gltf, .glb, .stl. Throws SceneError (located) or std::runtime_error.
#pragma once

#include <string>
#include <string_view>

#include "raygrid/scene/scene_desc.h"

namespace raygrid {

struct LoadOptions {
  Dialect dialect = Dialect::Auto;             // .ray only: force the Princeton or JHU/UVA conventions
  int nffConeSegments = kDefaultConeSegments;  // NFF only: facets per cone or cylinder; 0: exact open cones
  bool lenient = false;  // .ray only: unknown commands are warnings, not errors (RayReadOptions::lenient)
};

// The extensions loadScene reads, as the help and its own error list them.
inline constexpr std::string_view kSceneExtensions = ".ray, .nff, .nff.xz, .obj, .obj.xz, .ply, .gltf, .glb, .stl";

SceneDesc loadScene(const std::string& path, const LoadOptions& options = {});

}  // namespace raygrid
