// Uniform grid over triangles and spheres: flat cell offsets into one index array, 3D-DDA.
// PLACEHOLDER INTERFACE — the grid helper replaces the brute-force body with the real grid.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "raygrid/accel/traversal_stats.h"
#include "raygrid/geometry/sphere.h"
#include "raygrid/geometry/triangle.h"
#include "raygrid/math/box.h"

namespace raygrid {

// Cells along x, y, z; all zero means "choose automatically".
struct GridResolution {
  int nx = 0, ny = 0, nz = 0;
  bool isAuto() const { return nx == 0 && ny == 0 && nz == 0; }
  // "auto", "N" (N cells along the longest axis, the others by aspect) is NOT this: "N" means
  // N×N×N; "NXxNYxNZ" explicit. Throws std::invalid_argument with a clear message.
  static GridResolution parse(std::string_view text);
  std::string str() const;
};

struct GridSettings {
  GridResolution resolution;                       // auto by default
  std::size_t memoryLimitBytes = std::size_t(4) << 30;  // refuse grids larger than this
};

class Grid {
 public:
  void build(std::span<const Triangle> triangles, std::span<const Sphere> spheres, const GridSettings& settings);

  // Nearest hit among triangles and spheres in (0, tmax).
  [[nodiscard]] std::optional<Hit> intersect(const Ray& r, double tmax, TraversalStats* stats) const;
  [[nodiscard]] bool occluded(const Ray& r, double tmax, TraversalStats* stats) const;

  GridResolution resolution() const { return m_res; }
  Box bounds() const { return m_bounds; }
  std::size_t cellCount() const { return std::size_t(m_res.nx) * m_res.ny * m_res.nz; }
  std::size_t memoryBytes() const;
  double buildSeconds() const { return m_buildSeconds; }

 private:
  std::span<const Triangle> m_triangles;
  std::span<const Sphere> m_spheres;
  GridResolution m_res{1, 1, 1};
  Box m_bounds;
  double m_buildSeconds = 0;
};

}  // namespace raygrid
