// Top cells' boxes: the frame, and a cell's box quantized in it (the nested level accumulates the
// boxes while it bins the cell's primitives).
#include "raygrid/accel/grid/build_cell_bounds.h"

#include <algorithm>
#include <cmath>

namespace raygrid {

CellBoxFrame cellBoxFrame(const Vec3& cellSize, double magnitude) {
  const Vec3 growth = cellSize * (1.0 / 256) + cellBoxMargin(cellSize, magnitude) * 2.0;
  return {growth, (cellSize + growth * 2.0) * (1.0 / 255)};
}

void quantizeCellBox(const TopBinning& in, const CellBoxFrame& frame, std::size_t c, const Box& box, GridTopCell& tc) {
  const std::size_t nx = std::size_t(in.res.nx), ny = std::size_t(in.res.ny);
  const std::size_t k[3] = {c % nx, (c / nx) % ny, c / (nx * ny)};
  for (int a = 0; a < 3; ++a) {
    const double frameLo = in.lo[a] + double(k[a]) * in.cellSize[a] - frame.growth[a];
    // Outwards: the lower bound down to a step, the upper one up; the frame clips both.
    const double lo = std::floor((box.lo[a] - frameLo) / frame.step[a]);
    const double hi = std::ceil((box.hi[a] - frameLo) / frame.step[a]);
    tc.box[a] = std::uint8_t(std::clamp(lo, 0.0, 255.0));
    tc.box[3 + a] = std::uint8_t(std::clamp(hi, 0.0, 255.0));
  }
}

}  // namespace raygrid
