#include "raygrid/render/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>

#include "raygrid/render/camera_lanes.h"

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

void Camera::rays(const double* fx, const double* fy, int count, Ray* out) const {
  if (!cameraLanesAvailable()) {
    for (int k = 0; k < count; ++k) out[k] = ray(fx[k], fy[k]);
    return;
  }
  CameraLanes lanes;
  for (int k = 0; k < CameraLanes::kWidth; ++k) {
    // Lanes past count repeat the first point: finite values, not read.
    lanes.fx[k] = fx[k < count ? k : 0];
    lanes.fy[k] = fy[k < count ? k : 0];
  }
  const double corner[] = {m_corner.x, m_corner.y, m_corner.z}, stepX[] = {m_stepX.x, m_stepX.y, m_stepX.z},
               stepY[] = {m_stepY.x, m_stepY.y, m_stepY.z};
  cameraDirections(corner, stepX, stepY, count, lanes);
  for (int k = 0; k < count; ++k) out[k] = Ray{m_desc.eye, {lanes.dir[0][k], lanes.dir[1][k], lanes.dir[2][k]}};
}

Ray Camera::ray(double fx, double fy, Vec2 lens) const {
  const Ray pinhole = ray(fx, fy);
  if (!hasLens()) return pinhole;
  const Vec2 d = sampleDiskConcentric(lens.x, lens.y);
  const Vec3 focus = pinhole.at(m_desc.focusDistance / dot(pinhole.dir, m_d));
  const Vec3 origin = m_desc.eye + (m_r * d.x + m_u * d.y) * m_desc.lensRadius;
  return Ray{origin, normalize(focus - origin)};
}

Vec2 lensSample(const RandomStream& eye, std::uint32_t sample, std::uint32_t spp, std::uint64_t pixelKey) {
  // Child numbers count a ray's children from 0; the lens takes one no ray has that many of.
  constexpr std::uint32_t kLensChild = 0xFFFFFFF0u;
  constexpr std::uint64_t kLensOrder = 0x6C656E73u;  // "lens"
  const RandomStream lens = eye.child(kLensChild);
  if (spp <= 1) return {lens.uniform(0), lens.uniform(1)};
  const std::uint32_t stratum = permuteIndex(sample, spp, mix64(pixelKey ^ kLensOrder));
  return stratified2D(stratum, spp, lens.uniform(0), lens.uniform(1));
}

PixelFootprint pixelFootprint(const Camera& camera, int spp) {
  const double perPixel = 2 * std::tan(camera.desc().halfAngle) / std::max(1, camera.height());
  return PixelFootprint{camera.desc().eye, perPixel * std::max(0.125, 1 / std::sqrt(double(std::max(1, spp))))};
}

CameraDesc applyCameraOverrides(CameraDesc c, const CameraOverrides& o, const Box& sceneBounds) {
  if (o.lookFrom) c.eye = *o.lookFrom;
  if (o.lookAt) {
    if (lengthSquared(*o.lookAt - c.eye) == 0)
      throw std::invalid_argument("--look-at: the point is at the eye, so there is no view direction");
    c.dir = normalize(*o.lookAt - c.eye);
  }
  if (o.up) {
    if (lengthSquared(*o.up) == 0) throw std::invalid_argument("--up: the up vector is zero");
    c.up = normalize(*o.up);
  }
  if (o.lookAt || o.up) {
    if (length(cross(c.dir, normalize(c.up))) < 1e-9)
      throw std::invalid_argument("--up: the up vector is parallel to the view direction");
  }
  if (o.fovDegrees) {
    if (!(*o.fovDegrees > 0 && *o.fovDegrees < 180))
      throw std::invalid_argument(fmt::format("--fov: expected degrees between 0 and 180, got {}", *o.fovDegrees));
    c.halfAngle = 0.5 * *o.fovDegrees * std::numbers::pi / 180;
    c.angleSpansPixelCentres = false;
  }
  if (o.lensRadius) {
    if (!(*o.lensRadius >= 0)) throw std::invalid_argument("--aperture: expected a lens radius of 0 or more");
    c.lensRadius = *o.lensRadius;
    if (!o.focusDistance) {
      // Focus where the user looks, else on the middle of the scene.
      const Vec3 target = o.lookAt ? *o.lookAt : sceneBounds.empty() ? c.eye + c.dir : sceneBounds.center();
      const double along = dot(target - c.eye, normalize(c.dir));
      c.focusDistance = along > 0 ? along : std::max(length(target - c.eye), 1e-9);
    }
  }
  if (o.focusDistance) {
    if (!(*o.focusDistance > 0)) throw std::invalid_argument("--focus-distance: expected a positive distance");
    c.focusDistance = *o.focusDistance;
  }
  return c;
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
