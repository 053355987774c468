// Pinhole camera with square pixels: pixel (x, y) from the top-left, x right, y down.
// Centre ray: normalize(D + (2(x+0.5)/W − 1)·tanθ·(W/H)·R + (1 − 2(y+0.5)/H)·tanθ·U).
#pragma once

#include <cmath>

#include "raygrid/math/box.h"
#include "raygrid/math/ray.h"
#include "raygrid/math/sampling.h"
#include "raygrid/scene/framing_view.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

class Camera {
 public:
  Camera() = default;
  Camera(const CameraDesc& desc, int width, int height);

  // Ray through the continuous image point (fx, fy) in pixels: (x + 0.5, y + 0.5) is the
  // centre of pixel (x, y). Direction is unit length.
  // From steps per pixel computed once: the corner direction plus fx and fy steps right and down.
  Ray ray(double fx, double fy) const {
    const Vec3 d = m_corner + m_stepX * fx + m_stepY * fy;
    return Ray{m_desc.eye, d * (1.0 / std::sqrt(dot(d, d)))};
  }
  Ray pixelCentreRay(int x, int y) const { return ray(x + 0.5, y + 0.5); }

  const CameraDesc& desc() const { return m_desc; }
  int width() const { return m_width; }
  int height() const { return m_height; }
  Vec3 right() const { return m_r; }
  Vec3 up() const { return m_u; }
  Vec3 forward() const { return m_d; }

 private:
  CameraDesc m_desc;
  int m_width = 1, m_height = 1;
  Vec3 m_d{0, 0, -1}, m_r{1, 0, 0}, m_u{0, 1, 0};
  double m_tanX = 1, m_tanY = 1;
  // Direction through image point (0, 0), and its change per pixel along x and along y.
  Vec3 m_corner{-1, 1, -1}, m_stepX{2, 0, 0}, m_stepY{0, -2, 0};
};

// view (its direction, up and angle) moved back from box's centre until the box's bounding
// sphere fits the narrower of the two fields of view of an image width/height = aspect.
CameraDesc frameBox(const Box& box, const CameraDesc& view = threeQuarterView(), double aspect = 1.0);

// The scene's own camera, or the framing camera of a scene without one: framingView(scene)
// fitted to bounds (the world's, planes left out).
CameraDesc sceneCamera(const SceneDesc& scene, const Box& bounds, double aspect = 1.0);

}  // namespace raygrid
