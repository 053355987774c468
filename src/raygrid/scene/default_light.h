// The light that render and view give a scene without any (every OBJ, some course scenes): with
// none, the image shows only emission, ambient and background, which is black for most scenes.
#pragma once

#include <string>

#include "raygrid/scene/scene_desc.h"

namespace raygrid {

// A white directional light, diffuse and specular, travelling from over the left shoulder of a
// camera looking along view.dir with view.up up: a key light that shades every surface the
// camera sees from the front and casts shadows down and to the right, as photographers place one.
LightDesc defaultLight(const CameraDesc& view);

// defaultLight() of the scene's camera, or of the framing camera's orientation
// (scene/framing_view.h) when it has none.
LightDesc defaultLight(const SceneDesc& scene);
// Adds defaultLight(scene) to a scene without lights; returns whether it did.
bool addDefaultLight(SceneDesc& scene);

// What render and view print when they have added it (scenePath: the scene's file).
std::string defaultLightNote(const std::string& scenePath);

}  // namespace raygrid
