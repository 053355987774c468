// PLACEHOLDER: brute force behind the Grid interface until the real grid lands.
#include "raygrid/accel/grid.h"

#include <charconv>
#include <stdexcept>

#include <fmt/format.h>

namespace raygrid {

GridResolution GridResolution::parse(std::string_view text) {
  if (text == "auto") return {};
  auto num = [&](std::string_view s) {
    int v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size() || v <= 0)
      throw std::invalid_argument(fmt::format("grid resolution '{}': expected auto, N or NXxNYxNZ with N > 0", text));
    return v;
  };
  const auto x1 = text.find('x');
  if (x1 == std::string_view::npos) {
    const int n = num(text);
    return {n, n, n};
  }
  const auto x2 = text.find('x', x1 + 1);
  if (x2 == std::string_view::npos)
    throw std::invalid_argument(fmt::format("grid resolution '{}': expected auto, N or NXxNYxNZ", text));
  return {num(text.substr(0, x1)), num(text.substr(x1 + 1, x2 - x1 - 1)), num(text.substr(x2 + 1))};
}

std::string GridResolution::str() const {
  if (isAuto()) return "auto";
  return fmt::format("{}x{}x{}", nx, ny, nz);
}

void Grid::build(std::span<const Triangle> triangles, std::span<const Sphere> spheres, const GridSettings&) {
  m_triangles = triangles;
  m_spheres = spheres;
  m_bounds = {};
  for (const auto& t : triangles) m_bounds.extend(t.bounds());
  for (const auto& s : spheres) m_bounds.extend(s.bounds());
}

std::optional<Hit> Grid::intersect(const Ray& r, double tmax, TraversalStats* stats) const {
  std::optional<Hit> best;
  double t, u, v;
  for (std::uint32_t i = 0; i < m_triangles.size(); ++i)
    if (intersectTriangle(m_triangles[i], r, 0, tmax, t, u, v)) {
      tmax = t;
      best = Hit{t, {PrimKind::Triangle, i}, u, v};
    }
  for (std::uint32_t i = 0; i < m_spheres.size(); ++i)
    if (intersectSphere(m_spheres[i], r, 0, tmax, t)) {
      tmax = t;
      best = Hit{t, {PrimKind::Sphere, i}, 0, 0};
    }
  if (stats) stats->primTests += m_triangles.size() + m_spheres.size();
  return best;
}

bool Grid::occluded(const Ray& r, double tmax, TraversalStats* stats) const { return intersect(r, tmax, stats).has_value(); }

std::size_t Grid::memoryBytes() const { return 0; }

}  // namespace raygrid
