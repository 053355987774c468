// Navigation of the viewer's camera as pure math (no SDL): orbit around a pivot, pan, dolly,
// fly, look, speed, reset to the scene's camera and frame-all. Window pixels in, CameraDesc out.
#pragma once

#include "raygrid/math/box.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

// The camera is kept as an eye, a unit forward direction and a pivot on the forward ray at
// distance m_pivotDistance: orbiting, dollying and panning act around that pivot, and flying
// or looking carries the pivot along so that a later orbit turns around what is in front.
// The right vector stays perpendicular to the world up (the scene camera's up), so no
// operation ever rolls the horizon.
class CameraController {
 public:
  static constexpr double kSpeedFactor = 1.5;      // one +/− press
  static constexpr double kLookStep = 0.05;        // radians per arrow-key press
  static constexpr double kDollyFactor = 0.85;     // pivot distance multiplier per wheel notch
  static constexpr double kMaxElevation = 1.5533;  // 89°: forward never becomes parallel to up

  CameraController() = default;
  // home is the scene's camera; sceneBounds (triangles and spheres, may be empty) sizes the
  // fly speed and places the pivot.
  CameraController(const CameraDesc& home, const Box& sceneBounds);

  CameraDesc camera() const;
  Vec3 eye() const { return m_eye; }
  Vec3 forward() const { return m_forward; }
  Vec3 right() const;
  Vec3 up() const;
  Vec3 pivot() const { return m_eye + m_forward * m_pivotDistance; }
  double pivotDistance() const { return m_pivotDistance; }
  double speed() const { return m_speed; }
  double halfAngle() const { return m_halfAngle; }

  // Mouse drags in window pixels (x right, y down) over a window of the given size.
  // A drag across the whole width turns the camera half way round the pivot.
  void orbit(double dxPixels, double dyPixels, int windowWidth, int windowHeight);
  // Moves eye and pivot so that the point at the pivot's depth follows the mouse.
  void pan(double dxPixels, double dyPixels, int windowHeight);
  // Positive notches move towards the pivot, negative ones away.
  void dolly(double notches);

  // Moves by speed() world units per unit of each argument: forward (W +, S −),
  // right (D +, A −), up (E +, Q −).
  void fly(double forwardSteps, double rightSteps, double upSteps);
  // Turns the view about the eye: yaw about world up (positive turns left), pitch about right
  // (positive looks up). Elevation is clamped to ±kMaxElevation.
  void look(double yawRadians, double pitchRadians);

  void faster() { m_speed *= kSpeedFactor; }
  void slower() { m_speed /= kSpeedFactor; }

  void reset();
  // Keeps the viewing direction and moves back until the bounding sphere of box fits the
  // narrower field of view (aspect = width / height); an empty box leaves the camera as is.
  void frameAll(const Box& box, double aspect);

 private:
  void setForward(const Vec3& f);
  void rotateAboutPivot(double yawRadians, double pitchRadians);

  CameraDesc m_home;
  Box m_bounds;
  Vec3 m_worldUp{0, 1, 0};
  Vec3 m_eye{0, 0, 0};
  Vec3 m_forward{0, 0, -1};
  double m_pivotDistance = 1;
  double m_halfAngle = 0.5;
  double m_homeSpeed = 0.1;
  double m_speed = 0.1;
};

}  // namespace raygrid
