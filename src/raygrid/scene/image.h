// A linear-RGB image of doubles: the output of the film (textures are TextureImages).
// Row 0 is the top row as displayed; (x, y) with y downward, like the camera's pixels.
#pragma once

#include <cstddef>
#include <vector>

#include "raygrid/math/vec3.h"
#include "raygrid/scene/bulk_allocator.h"

namespace raygrid {

struct Image {
  int width = 0;
  int height = 0;
  // width * height, row-major from the top row; huge pages when large (a 1024² film's image
  // took 6,000 page faults in 4 KiB pages).
  SceneVector<Color> pixels;

  Image() = default;
  Image(int w, int h, Color fill = {}) : width(w), height(h), pixels(std::size_t(w) * h, fill) {}
  bool empty() const { return width <= 0 || height <= 0; }
  Color& at(int x, int y) { return pixels[std::size_t(y) * width + x]; }
  const Color& at(int x, int y) const { return pixels[std::size_t(y) * width + x]; }
};

}  // namespace raygrid
