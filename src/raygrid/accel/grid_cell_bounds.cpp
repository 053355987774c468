// Top cells' boxes: per occupied cell, the union of its references' bounding boxes, quantized.
#include "raygrid/accel/grid_cell_bounds.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace raygrid {

namespace {

// The binner's margin (grid_binner.h) for any primitive inside the grid: a millionth of a cell
// plus 1e-11 of the coordinates' magnitude, which bounds every in-grid primitive's own.
Vec3 bindingMargin(const Vec3& cellSize, double magnitude) { return cellSize * 1e-6 + Vec3(1e-11 * magnitude); }

}  // namespace

CellBoxFrame cellBoxFrame(const Vec3& cellSize, double magnitude) {
  const Vec3 growth = cellSize * (1.0 / 256) + bindingMargin(cellSize, magnitude) * 2.0;
  return {growth, (cellSize + growth * 2.0) * (1.0 / 255)};
}

void boundTopCells(const TopBinning& in, const CellBoxFrame& frame, BulkVector<GridTopCell>& top) {
  const Vec3 margin = bindingMargin(in.cellSize, in.magnitude);
  const std::size_t nx = std::size_t(in.res.nx), ny = std::size_t(in.res.ny);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, top.size(), 1024), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t c = r.begin(); c != r.end(); ++c) {
          if (in.offsets[c + 1] == in.offsets[c]) continue;
          const std::size_t k[3] = {c % nx, (c / nx) % ny, c / (nx * ny)};
          Vec3 frameLo;
          for (int a = 0; a < 3; ++a) frameLo[a] = in.lo[a] + double(k[a]) * in.cellSize[a] - frame.growth[a];
          Box box;
          for (std::uint32_t i = in.offsets[c]; i < in.offsets[c + 1]; ++i) {
            const std::uint32_t ref = in.refs[i], index = ref & gridref::kIndexMask;
            const Box b = (ref & gridref::kSphereBit) ? in.spheres[index].bounds() : in.triangles[index].bounds();
            box.extend(b.lo - margin);
            box.extend(b.hi + margin);
          }
          for (int a = 0; a < 3; ++a) {
            // Outwards: the lower bound down to a step, the upper one up; the frame clips both.
            const double lo = std::floor((box.lo[a] - frameLo[a]) / frame.step[a]);
            const double hi = std::ceil((box.hi[a] - frameLo[a]) / frame.step[a]);
            top[c].box[a] = std::uint8_t(std::clamp(lo, 0.0, 255.0));
            top[c].box[3 + a] = std::uint8_t(std::clamp(hi, 0.0, 255.0));
          }
        }
      });
}

}  // namespace raygrid
