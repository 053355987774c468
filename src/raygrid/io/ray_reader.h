// Reader of the .ray scene-graph format (Princeton, JHU and UVA dialects, raygrid extensions);
// docs/ray-format.md describes what it accepts. Produces a world-space SceneDesc.
#pragma once

#include <string>

#include "raygrid/scene/scene_desc.h"

namespace raygrid {

struct RayReadOptions {
  // Auto: each file's dialect comes from its first #material (16 numbers: Princeton, 18: JHU),
  // else from the including file; a top file without one takes the dialect of the first file
  // of its tree that shows one, else JHU. Princeton or Jhu force it for every file.
  Dialect dialect = Dialect::Auto;
  // An unknown command is an error (a typo would drop its object); lenient reads skip it with a
  // warning instead, for files written for other course variants.
  bool lenient = false;
};

// Reads path and the sub-scenes it includes. The result's dialect is the top file's,
// camera.halfAngle is already the half angle, dialectNote says how the dialect was chosen, and
// warnings hold everything that was skipped or repaired. Throws SceneError, located at
// file:line:col with the offending line and the include chain, on anything it cannot read.
SceneDesc readRayFile(const std::string& path, const RayReadOptions& options = {});

}  // namespace raygrid
