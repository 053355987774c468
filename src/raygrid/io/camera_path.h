// Camera paths for frame sequences: a file of `#camera` lines (as the viewer's C key prints
// them) read into cameras, and the numbered output names of the frames they render.
#pragma once

#include <string>
#include <vector>

#include "raygrid/scene/scene_desc.h"

namespace raygrid {

// One camera per `#camera px py pz  dx dy dz  ux uy uz  ha [radius focus]` line, ha in the
// convention of dialect (the scene's, as the viewer prints it: JHU the full vertical angle,
// Princeton the half angle). Blank lines and `//` comments are skipped. Throws SceneError at
// file:line for anything else, and for a file without cameras.
std::vector<CameraDesc> readCameraPath(const std::string& path, Dialect dialect);

// pattern with its one printf-style `%d` or `%0Nd` replaced by frame. Throws
// std::invalid_argument when the pattern has none, or more than one.
std::string framePath(const std::string& pattern, int frame);

}  // namespace raygrid
