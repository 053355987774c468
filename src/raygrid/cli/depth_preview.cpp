#include "raygrid/cli/depth_preview.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

namespace raygrid {

DepthRange mapDepthForDisplay(Image& image) {
  DepthRange r;
  r.nearest = INFINITY;
  r.farthest = -INFINITY;
  for (const Color& c : image.pixels)
    if (std::isfinite(c.x)) {
      r.nearest = std::min(r.nearest, c.x);
      r.farthest = std::max(r.farthest, c.x);
      ++r.hits;
    }
  if (r.hits == 0) r.nearest = r.farthest = 0;
  const double span = r.farthest - r.nearest;
  for (Color& c : image.pixels) {
    double v = 0;
    if (std::isfinite(c.x)) v = span > 0 ? 1.0 - (1.0 - kFarthestGrey) * (c.x - r.nearest) / span : 1.0;
    c = Color(v);
  }
  return r;
}

std::string depthMappingNote(const std::string& path, const DepthRange& r) {
  if (r.hits == 0) return fmt::format("{}: depth: no ray hit anything: the image is black", path);
  return fmt::format(
      "{}: depth mapped to 8 bits: white at the nearest hit ({:.6g}), grey {} at the farthest ({:.6g}), black where "
      "nothing was hit; write .pfm or .exr for the distances themselves",
      path, r.nearest, int(std::lround(kFarthestGrey * 255)), r.farthest);
}

}  // namespace raygrid
