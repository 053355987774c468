// Shared by the subcommands: load a scene, build its world, choose its camera and resolution.
// Errors are reported by the caller; these functions throw SceneError or std::runtime_error.
#pragma once

#include <string>

#include "raygrid/accel/world.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/render/camera.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

struct Resolution {
  int width = 0, height = 0;  // 0: not given
};

// "WxH" or "N" (square). Throws std::invalid_argument with a clear message.
Resolution parseResolution(const std::string& text);
Dialect parseDialect(const std::string& text);

// Refuses (std::runtime_error) a film of width x height that could not fit in memory, with a
// clear message instead of a failure inside an allocation.
void checkFilmFits(int width, int height);

// The scene's camera, or one that frames the world when the scene has none.
CameraDesc sceneCamera(const SceneDesc& desc, const World& world);

}  // namespace raygrid
