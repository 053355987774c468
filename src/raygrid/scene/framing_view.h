// Where a scene without a camera is seen from: the orientation of the framing camera, which the
// default light follows too (render/camera.h fits its eye to the scene's bounds).
#pragma once

#include "raygrid/scene/scene_desc.h"

namespace raygrid {

// Looking at the scene from in front (+z), above (+y) and to the right, at a three-quarter
// angle, with +y up; the eye is left at the origin.
CameraDesc threeQuarterView();

// threeQuarterView(), turned towards the normal of a scene whose triangles all lie in one plane
// (and that has no spheres or cones) until the view is at least kMinFlatElevation above that
// plane: a flat scene is never seen edge-on.
CameraDesc framingView(const SceneDesc& scene);

constexpr double kMinFlatElevation = 0.6;  // radians, about 34 degrees

}  // namespace raygrid
