#include "raygrid/viewer/camera_controller.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace raygrid {

namespace {

// Any unit vector perpendicular to v (v unit): used when a direction degenerates.
Vec3 anyPerpendicular(const Vec3& v) {
  const Vec3 a = std::abs(v.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  return normalize(cross(v, a));
}

// Distance from the eye to the pivot for a fresh view: the depth of the scene's centre along
// the view, so that the first orbit turns around the middle of what is shown.
double initialPivotDistance(const Vec3& eye, const Vec3& forward, const Box& bounds) {
  if (bounds.empty()) return 1.0;
  const Vec3 toCentre = bounds.center() - eye;
  const double along = dot(toCentre, forward);
  const double diagonal = length(bounds.size());
  const double minimum = std::max(diagonal * 1e-3, 1e-9);
  if (along > minimum) return along;
  return std::max(length(toCentre), std::max(diagonal * 0.5, minimum));
}

}  // namespace

CameraController::CameraController(const CameraDesc& home, const Box& sceneBounds)
    : m_home(home), m_bounds(sceneBounds) {
  const Vec3 dir = normalize(home.dir);
  Vec3 up = normalize(home.up);
  // An up hint parallel to the view (or missing) would leave right undefined.
  if (lengthSquared(up) == 0 || length(cross(up, dir)) < 1e-9) up = anyPerpendicular(dir);
  m_worldUp = up;
  m_homeSpeed = sceneBounds.empty() ? 0.1 : std::max(length(sceneBounds.size()) * 0.02, 1e-9);
  reset();
}

void CameraController::reset() {
  m_eye = m_home.eye;
  m_forward = normalize(m_home.dir);
  if (lengthSquared(m_forward) == 0) m_forward = Vec3{0, 0, -1};
  m_halfAngle = m_home.halfAngle;
  m_speed = m_homeSpeed;
  m_pivotDistance = initialPivotDistance(m_eye, m_forward, m_bounds);
}

CameraDesc CameraController::camera() const {
  CameraDesc c = m_home;
  c.eye = m_eye;
  c.dir = m_forward;
  c.up = up();
  c.halfAngle = m_halfAngle;
  return c;
}

Vec3 CameraController::right() const {
  const Vec3 r = cross(m_forward, m_worldUp);
  return length(r) > 1e-12 ? normalize(r) : anyPerpendicular(m_forward);
}

Vec3 CameraController::up() const { return normalize(cross(right(), m_forward)); }

void CameraController::setForward(const Vec3& f) {
  const Vec3 n = normalize(f);
  if (lengthSquared(n) > 0) m_forward = n;
}

void CameraController::look(double yawRadians, double pitchRadians) {
  const double sinElevation = std::clamp(dot(m_forward, m_worldUp), -1.0, 1.0);
  const double elevation = std::clamp(std::asin(sinElevation) + pitchRadians, -kMaxElevation, kMaxElevation);
  Vec3 horizontal = m_forward - m_worldUp * sinElevation;
  // Looking straight along up (only possible from a scene camera): take right's horizon.
  horizontal = length(horizontal) > 1e-12 ? normalize(horizontal) : normalize(cross(m_worldUp, right()));
  const Vec3 side = cross(m_worldUp, horizontal);  // a quarter turn to the left
  horizontal = normalize(horizontal * std::cos(yawRadians) + side * std::sin(yawRadians));
  setForward(horizontal * std::cos(elevation) + m_worldUp * std::sin(elevation));
}

void CameraController::rotateAboutPivot(double yawRadians, double pitchRadians) {
  const Vec3 p = pivot();
  look(yawRadians, pitchRadians);
  m_eye = p - m_forward * m_pivotDistance;
}

void CameraController::orbit(double dxPixels, double dyPixels, int windowWidth, int windowHeight) {
  (void)windowHeight;  // both axes use the width so that a drag turns equally either way
  const double perPixel = std::numbers::pi / std::max(windowWidth, 1);
  // Grabbing the scene: dragging right swings the camera to the left round the pivot, so the
  // view turns right; dragging down lifts the camera, so it looks further down.
  rotateAboutPivot(-dxPixels * perPixel, -dyPixels * perPixel);
}

void CameraController::pan(double dxPixels, double dyPixels, int windowHeight) {
  const double worldPerPixel = 2.0 * m_pivotDistance * std::tan(m_halfAngle) / std::max(windowHeight, 1);
  m_eye += (right() * -dxPixels + up() * dyPixels) * worldPerPixel;
}

void CameraController::dolly(double notches) {
  const Vec3 p = pivot();
  const double minimum = m_bounds.empty() ? 1e-9 : std::max(length(m_bounds.size()) * 1e-6, 1e-12);
  m_pivotDistance = std::max(m_pivotDistance * std::pow(kDollyFactor, notches), minimum);
  m_eye = p - m_forward * m_pivotDistance;
}

void CameraController::fly(double forwardSteps, double rightSteps, double upSteps) {
  m_eye += (m_forward * forwardSteps + right() * rightSteps + up() * upSteps) * m_speed;
}

void CameraController::frameAll(const Box& box, double aspect) {
  if (box.empty()) return;
  const double radius = std::max(length(box.size()) * 0.5, 1e-9);
  const double tanHalf = std::tan(m_halfAngle);
  const double narrower = std::min(m_halfAngle, std::atan(tanHalf * std::max(aspect, 1e-6)));
  m_pivotDistance = radius / std::sin(std::max(narrower, 1e-6));
  m_eye = box.center() - m_forward * m_pivotDistance;
}

}  // namespace raygrid
