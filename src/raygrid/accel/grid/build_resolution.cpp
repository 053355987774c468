// Grid resolution: the text form (auto, N, NXxNYxNZ), the automatic rule and the grid cushion.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "raygrid/accel/grid/grid.h"

namespace raygrid {

namespace {

constexpr std::string_view kExpected = "expected auto, N or NXxNYxNZ with integers N > 0";

int parseCount(std::string_view whole, std::string_view part) {
  int v = 0;
  const auto [p, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
  if (ec == std::errc::result_out_of_range)
    throw std::invalid_argument(fmt::format("grid resolution '{}': '{}' is too large", whole, part));
  if (part.empty() || ec != std::errc() || p != part.data() + part.size())
    throw std::invalid_argument(fmt::format("grid resolution '{}': '{}' is not a number; {}", whole, part, kExpected));
  if (v <= 0)
    throw std::invalid_argument(fmt::format("grid resolution '{}': {} cells on an axis; {}", whole, v, kExpected));
  return v;
}

double maxAbs(const Vec3& v) { return maxComponent(vabs(v)); }

}  // namespace

GridResolution GridResolution::parse(std::string_view text) {
  if (text == "auto") return {};
  if (text.empty()) throw std::invalid_argument(fmt::format("grid resolution is empty; {}", kExpected));
  const auto x1 = text.find('x');
  if (x1 == std::string_view::npos) {
    const int n = parseCount(text, text);
    return {n, n, n};
  }
  const auto x2 = text.find('x', x1 + 1);
  if (x2 == std::string_view::npos)
    throw std::invalid_argument(fmt::format("grid resolution '{}': two axes given; {}", text, kExpected));
  return {parseCount(text, text.substr(0, x1)), parseCount(text, text.substr(x1 + 1, x2 - x1 - 1)),
          parseCount(text, text.substr(x2 + 1))};
}

std::string GridResolution::str() const {
  if (isAuto()) return "auto";
  return fmt::format("{}x{}x{}", nx, ny, nz);
}

Box cushionedBounds(const Box& primitives) {
  if (primitives.empty()) return primitives;
  // Relative to the largest extent so a flat axis gets the same cushion as the others; the
  // magnitude term covers a box that is a point far from the origin, the last resort a point
  // at the origin.
  const double extent = maxComponent(primitives.size());
  const double magnitude = std::max(maxAbs(primitives.lo), maxAbs(primitives.hi));
  double pad = std::max(extent * 1e-6, magnitude * 1e-12);
  if (!(pad >= 1e-300)) pad = 1;
  Box b = primitives;
  b.lo -= Vec3(pad);
  b.hi += Vec3(pad);
  return b;
}

double autoLambda(std::size_t primitiveCount) {
  if (primitiveCount == 0) return kMaxAutoLambda;
  return std::clamp(kAutoTopCells / double(primitiveCount), kMinAutoLambda, kMaxAutoLambda);
}

GridResolution autoResolution(const Box& bounds, std::size_t primitiveCount, double lambda, int maxPerAxis) {
  if (bounds.empty() || primitiveCount == 0) return {1, 1, 1};
  const Vec3 size = bounds.size();
  const double target = std::max(1.0, lambda * double(primitiveCount));
  bool active[3];
  for (int a = 0; a < 3; ++a) active[a] = size[a] > 0;
  int res[3] = {1, 1, 1};
  // Cubic cells of side s with product(size / s) = target over the active axes; an axis thinner
  // than one cell (the floor under a teapot, a single quad) gets one cell and drops out, so the
  // others share the whole count instead of wasting it on empty layers.
  for (int round = 0; round < 3; ++round) {
    int dims = 0;
    double measure = 1;
    for (int a = 0; a < 3; ++a)
      if (active[a]) {
        ++dims;
        measure *= size[a];
      }
    if (dims == 0) break;
    const double side = std::pow(measure / target, 1.0 / dims);
    bool dropped = false;
    for (int a = 0; a < 3; ++a)
      if (active[a] && size[a] <= side) {
        active[a] = false;
        dropped = true;
      }
    if (dropped) continue;
    for (int a = 0; a < 3; ++a)
      if (active[a]) res[a] = int(std::clamp(std::round(size[a] / side), 1.0, double(maxPerAxis)));
    break;
  }
  return {res[0], res[1], res[2]};
}

}  // namespace raygrid
