#include "raygrid/scene/image.h"

#include <cmath>

namespace raygrid {

namespace {
int wrap(int i, int n) {
  const int r = i % n;
  return r < 0 ? r + n : r;
}
}  // namespace

Color Image::bilinear(double s, double t) const {
  if (empty()) return Color(1.0);
  // Image rows run top to bottom, texture t runs bottom to top.
  const double fx = s * width - 0.5;
  const double fy = (1.0 - t) * height - 0.5;
  const double x0f = std::floor(fx), y0f = std::floor(fy);
  const double ax = fx - x0f, ay = fy - y0f;
  const int x0 = wrap(int(x0f), width), y0 = wrap(int(y0f), height);
  const int x1 = wrap(x0 + 1, width), y1 = wrap(y0 + 1, height);
  return at(x0, y0) * ((1 - ax) * (1 - ay)) + at(x1, y0) * (ax * (1 - ay)) + at(x0, y1) * ((1 - ax) * ay) +
         at(x1, y1) * (ax * ay);
}

}  // namespace raygrid
