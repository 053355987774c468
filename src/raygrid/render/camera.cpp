#include "raygrid/render/camera.h"

#include <algorithm>
#include <cmath>

namespace raygrid {

Camera::Camera(const CameraDesc& desc, int width, int height) : m_desc(desc), m_width(width), m_height(height) {
  m_d = normalize(desc.dir);
  m_r = normalize(cross(m_d, desc.up));
  if (lengthSquared(m_r) == 0 || !isFinite(m_r)) {
    // Up parallel to the view direction: pick any perpendicular so the camera still works.
    m_r = Frame::fromZ(m_d).s;
  }
  m_u = cross(m_r, m_d);
  double tanHalf = std::tan(desc.halfAngle);
  // NFF measures the angle between the centres of the first and last rows, so the edge
  // of the image lies half a pixel further out.
  if (desc.angleSpansPixelCentres && height > 1) tanHalf /= (1.0 - 1.0 / height);
  m_tanY = tanHalf;
  m_tanX = tanHalf * double(width) / double(height);
  m_corner = m_d - m_r * m_tanX + m_u * m_tanY;
  m_stepX = m_r * (2.0 * m_tanX / width);
  m_stepY = m_u * (-2.0 * m_tanY / height);
}

CameraDesc frameBox(const Box& box, const CameraDesc& view, double aspect) {
  CameraDesc c = view;
  if (box.empty()) return c;
  const Vec3 centre = box.center();
  const double radius = std::max(length(box.size()) * 0.5, 1e-6);
  // A portrait image is narrower across than up and down: the sphere must fit both ways.
  const double fit = aspect < 1 ? std::atan(std::tan(view.halfAngle) * aspect) : view.halfAngle;
  c.eye = centre - normalize(view.dir) * (radius / std::sin(fit));
  return c;
}

CameraDesc sceneCamera(const SceneDesc& scene, const Box& bounds, double aspect) {
  return scene.hasCamera ? scene.camera : frameBox(bounds, framingView(scene), aspect);
}

}  // namespace raygrid
