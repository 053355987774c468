#include "raygrid/render/aov_heatmap.h"

#include <algorithm>

#include <fmt/format.h>

#include "raygrid/render/aov.h"
#include "raygrid/render/colour_map.h"

namespace raygrid {

AovRange aovRange(const Image& values, const Image* weights) {
  AovRange r;
  double sum = 0;
  for (std::size_t i = 0; i < values.pixels.size(); ++i) {
    if (weights && !(weights->pixels[i].x > 0)) continue;
    const double v = values.pixels[i].x;
    r.min = r.pixels == 0 ? v : std::min(r.min, v);
    r.max = r.pixels == 0 ? v : std::max(r.max, v);
    sum += v;
    ++r.pixels;
  }
  if (r.pixels > 0) r.mean = sum / double(r.pixels);
  return r;
}

double heatmapTop(const AovRange& range, double requested) {
  return requested > 0 ? requested : std::max(1.0, range.max);
}

Image aovDisplayImage(Image out, Aov aov, double top) {
  if (isCountAov(aov)) {
    for (Color& c : out.pixels) c = viridis(c.x / top);
  } else if (aov == Aov::Normal) {
    for (Color& c : out.pixels)
      if (c.x != 0 || c.y != 0 || c.z != 0) c = 0.5 * (c + Color(1.0));  // a miss stays black
  }
  return out;
}

std::string aovLegendText(Aov aov, const AovRange& range, double top) {
  return fmt::format("{} per ray: min {:g}, max {:g}, mean {:.3f} over {} pixels; colour map viridis 0 to {:g}",
                     aovName(aov), range.min, range.max, range.mean, range.pixels, top);
}

std::string aovLegendShort(Aov aov, const AovRange& range, double top) {
  return fmt::format("{} {:g}-{:g} mean {:.2f} (map 0-{:g})", aovName(aov), range.min, range.max, range.mean, top);
}

}  // namespace raygrid
