#include "raygrid/io/camera_path.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "raygrid/io/scene_error.h"

namespace raygrid {

std::vector<CameraDesc> readCameraPath(const std::string& path, Dialect dialect) {
  std::ifstream in(path);
  if (!in) throw SceneError(SourceLocation{path, 0, 0}, "cannot open the camera path");
  std::vector<CameraDesc> cameras;
  int lineNumber = 0;
  for (std::string line; std::getline(in, line);) {
    ++lineNumber;
    const std::string text = line;
    if (const auto comment = line.find("//"); comment != std::string::npos) line.erase(comment);
    std::istringstream words(line);
    std::string word;
    if (!(words >> word)) continue;
    auto fail = [&](const std::string& message) {
      throw SceneError(SourceLocation{path, lineNumber, 0}, message, text);
    };
    if (word != "#camera") fail(fmt::format("expected a '#camera' line, found '{}'", word));
    std::vector<double> v;
    while (words >> word) {
      double x = 0;
      const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), x);
      if (ec != std::errc() || end != word.data() + word.size() || !std::isfinite(x))
        fail(fmt::format("expected a number, found '{}'", word));
      v.push_back(x);
    }
    if (v.size() != 10 && v.size() != 12)
      fail(fmt::format("expected 10 numbers (px py pz dx dy dz ux uy uz ha) or 12 (... ha radius focus), got {}",
                       v.size()));
    CameraDesc c;
    c.eye = Vec3(v[0], v[1], v[2]);
    c.dir = Vec3(v[3], v[4], v[5]);
    c.up = Vec3(v[6], v[7], v[8]);
    if (lengthSquared(c.dir) == 0 || lengthSquared(c.up) == 0 ||
        length(cross(normalize(c.dir), normalize(c.up))) < 1e-9)
      fail("the view direction and the up vector must be non-zero and not parallel");
    c.dir = normalize(c.dir);
    c.up = normalize(c.up);
    c.halfAngle = dialect == Dialect::Princeton ? v[9] : 0.5 * v[9];
    if (!(c.halfAngle > 0 && c.halfAngle < 0.5 * std::numbers::pi))
      fail(fmt::format("the angle {} is outside the {} convention's range", v[9],
                       dialect == Dialect::Princeton ? "half-angle" : "full-angle"));
    if (v.size() == 12) {
      if (v[10] < 0 || v[11] <= 0) fail("the lens radius must not be negative and the focus distance must be positive");
      c.lensRadius = v[10];
      c.focusDistance = v[11];
    }
    cameras.push_back(c);
  }
  if (cameras.empty()) throw SceneError(SourceLocation{path, 0, 0}, "the camera path holds no '#camera' line");
  return cameras;
}

std::string framePath(const std::string& pattern, int frame) {
  std::string out;
  int found = 0;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') {
      out += pattern[i];
      continue;
    }
    std::size_t j = i + 1;
    int width = 0;
    while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) && j - i <= 3)
      width = width * 10 + (pattern[j++] - '0');
    if (j >= pattern.size() || pattern[j] != 'd')
      throw std::invalid_argument(fmt::format("output '{}': only %d or %0Nd may follow a '%'", pattern));
    out += fmt::format("{:0{}}", frame, width);
    ++found;
    i = j;
  }
  if (found != 1)
    throw std::invalid_argument(fmt::format(
        "output '{}': a camera path needs one %d or %0Nd in the output name for the frame number", pattern));
  return out;
}

}  // namespace raygrid
