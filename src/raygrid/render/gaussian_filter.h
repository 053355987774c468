// Pixel filter: samples jittered within `radius` pixels of the pixel centre, each weighted by a
// Gaussian of its distance to the centre; the film divides by the weight sum (per-pixel normalization).
#pragma once

#include <cmath>

#include "raygrid/math/vec3.h"

namespace raygrid {

struct GaussianFilter {
  double radius = 1.0;  // pixels: samples cover [-radius, radius]² around the centre
  double sigma = 0.5;   // pixels

  // Offset from the pixel centre for a point u in [0,1)².
  Vec2 offset(Vec2 u) const { return {(2 * u.x - 1) * radius, (2 * u.y - 1) * radius}; }
  double weight(Vec2 offset) const {
    return std::exp(-(offset.x * offset.x + offset.y * offset.y) / (2 * sigma * sigma));
  }
};

}  // namespace raygrid
