#include "raygrid/cli/scene_setup.h"

#include <charconv>
#include <stdexcept>

#include <unistd.h>

#include <fmt/format.h>

namespace raygrid {

Resolution parseResolution(const std::string& text) {
  auto num = [&](std::string_view s) {
    int v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size() || v <= 0 || v > 65536)
      throw std::invalid_argument(fmt::format("resolution '{}': expected WxH or N with 1 <= N <= 65536", text));
    return v;
  };
  const auto x = text.find('x');
  if (x == std::string::npos) {
    const int n = num(text);
    return {n, n};
  }
  return {num(std::string_view(text).substr(0, x)), num(std::string_view(text).substr(x + 1))};
}

Dialect parseDialect(const std::string& text) {
  if (text == "auto") return Dialect::Auto;
  if (text == "princeton") return Dialect::Princeton;
  if (text == "jhu" || text == "uva") return Dialect::Jhu;
  throw std::invalid_argument(fmt::format("dialect '{}': expected auto, princeton or jhu", text));
}

void checkFilmFits(int width, int height) {
  // The film holds a colour sum and a weight sum per pixel.
  const double bytes = double(width) * double(height) * double(sizeof(Color) + sizeof(double));
  const double physical = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (physical > 0 && bytes > 0.5 * physical)
    throw std::runtime_error(fmt::format("image {}x{} needs {:.1f} GiB of film, more than half of this machine's {:.1f} GiB",
                                         width, height, bytes / (1 << 30), physical / (1 << 30)));
}

CameraDesc sceneCamera(const SceneDesc& desc, const World& world) {
  if (desc.hasCamera) return desc.camera;
  return frameBox(world.bounds());
}

}  // namespace raygrid
