#include "raygrid/cli/camera_options.h"

#include <charconv>
#include <cmath>

#include <CLI/CLI.hpp>

namespace raygrid {

std::optional<Vec3> parseVec3(const std::string& text) {
  double c[3];
  const char* p = text.data();
  const char* end = text.data() + text.size();
  for (int i = 0; i < 3; ++i) {
    if (i > 0) {
      if (p == end || *p != ',') return std::nullopt;
      ++p;
    }
    const auto [next, ec] = std::from_chars(p, end, c[i]);
    if (ec != std::errc() || !std::isfinite(c[i])) return std::nullopt;
    p = next;
  }
  if (p != end) return std::nullopt;
  return Vec3(c[0], c[1], c[2]);
}

void addCameraOptions(CLI::App& cmd, CameraOverrides& o) {
  const CLI::Validator vec3(
      [](std::string& s) { return parseVec3(s) ? std::string() : "expected X,Y,Z (three numbers), got '" + s + "'"; },
      "X,Y,Z");
  auto point = [&](const char* name, std::optional<Vec3>& target, const char* help) {
    cmd.add_option_function<std::string>(
           name, [&target](const std::string& s) { target = parseVec3(s); }, help)
        ->check(vec3);
  };
  point("--look-from", o.lookFrom, "camera position, overriding the scene's");
  point("--look-at", o.lookAt, "point the camera looks at (turns the scene's camera towards it)");
  point("--up", o.up, "camera up vector");
  cmd.add_option_function<double>(
         "--fov", [&o](double v) { o.fovDegrees = v; }, "vertical field of view in degrees, overriding the scene's")
      ->check(CLI::Range(1e-6, 179.999));
  cmd.add_option_function<double>(
         "--aperture", [&o](double v) { o.lensRadius = v; },
         "thin-lens radius in scene units (depth of field; 0: a pinhole)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option_function<double>(
         "--focus-distance", [&o](double v) { o.focusDistance = v; },
         "distance to the plane in focus, along the view (default: the --look-at point, else the scene's centre)")
      ->check(CLI::PositiveNumber);
}

}  // namespace raygrid
