#include "raygrid/scene/default_light.h"

#include <cmath>

#include "raygrid/scene/framing_view.h"

namespace raygrid {

LightDesc defaultLight(const CameraDesc& view) {
  const Vec3 forward = normalize(view.dir);
  Vec3 right = cross(forward, view.up);
  // A degenerate up (parallel to the view) still gets a light, from above in world y or x.
  if (!(length(right) > 1e-9)) right = cross(forward, std::abs(forward.y) < 0.9 ? Vec3(0, 1, 0) : Vec3(1, 0, 0));
  right = normalize(right);
  const Vec3 up = cross(right, forward);
  LightDesc light;
  light.kind = LightKind::Directional;
  // Down and to the right as it travels: it comes from above the camera's left shoulder, some
  // 30 degrees up and 20 to the side of the view.
  light.direction = normalize(forward - 0.55 * up + 0.35 * right);
  return light;
}

LightDesc defaultLight(const SceneDesc& scene) {
  return defaultLight(scene.hasCamera ? scene.camera : framingView(scene));
}

bool addDefaultLight(SceneDesc& scene) {
  if (!scene.lights.empty()) return false;
  scene.lights.push_back(defaultLight(scene));
  return true;
}

std::string defaultLightNote(const std::string& scenePath) {
  return scenePath +
         ": warning: the scene has no lights: lit by a default directional light from over the camera's left "
         "shoulder (--no-default-light: unlit)";
}

}  // namespace raygrid
