// The camera options of 'render' and 'view': --look-from, --look-at, --up, --fov, --aperture,
// --focus-distance, each overriding that part of the scene's camera (render/camera.h).
#pragma once

#include <optional>
#include <string>

#include "raygrid/render/camera.h"

namespace CLI {
class App;
}

namespace raygrid {

// "X,Y,Z" as three finite numbers; nullopt for anything else.
std::optional<Vec3> parseVec3(const std::string& text);

void addCameraOptions(CLI::App& cmd, CameraOverrides& overrides);

}  // namespace raygrid
