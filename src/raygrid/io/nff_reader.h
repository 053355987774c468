// Reader for Eric Haines's Neutral File Format as the Standard Procedural Databases write it
// (docs/formats.md): camera, lights, Phong materials, spheres, polygons, open cones.
#pragma once

#include <string>
#include <string_view>

#include "raygrid/scene/scene_desc.h"

namespace raygrid {

struct NffReadOptions {
  // Facets around each cone or cylinder. With smooth normals the shading is round at any
  // count; the silhouette deviates from a circle by r·(1 − cos(π/n)): 0.12 % of the radius at
  // 64, under a pixel for any cylinder narrower than about 800 pixels on screen. 0: none, each
  // `c` becomes one exact open cone (SceneDesc::cones).
  int coneSegments = kDefaultConeSegments;
};

// Reads path, which must be a regular file (file_access.h); a name ending in .xz is decompressed
// by liblzma on the fly. Throws SceneError located at file:line:col for malformed input or when
// memory runs out, std::runtime_error when the file cannot be opened or decompressed.
SceneDesc readNffFile(const std::string& path, const NffReadOptions& options = {});

// Reads NFF text held in memory; fileName is used in error messages and as sourcePath.
SceneDesc readNffText(std::string_view text, const std::string& fileName, const NffReadOptions& options = {});

}  // namespace raygrid
