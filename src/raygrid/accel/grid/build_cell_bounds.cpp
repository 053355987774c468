// Top cells' boxes: the frame, and a cell's box quantized in it (the nested level accumulates the
// boxes while it bins the cell's primitives).
#include "raygrid/accel/grid/build_cell_bounds.h"

#include <algorithm>
#include <cstdint>

namespace raygrid {

CellBoxFrame cellBoxFrame(const Vec3& cellSize, double magnitude) {
  const Vec3 growth = cellSize * (1.0 / 256) + cellBoxMargin(cellSize, magnitude) * 2.0;
  return {growth, (cellSize + growth * 2.0) * (1.0 / 255)};
}

namespace {

// Top cell c's x, y, z: two divisions, not three (one gives quotient and remainder), in 32 bits
// where c fits.
template <class U>
void cellCoordinates(std::size_t c, GridResolution res, std::size_t k[3]) {
  const U nx = U(res.nx), ny = U(res.ny), row = U(c) / nx;
  k[0] = std::size_t(U(c) - row * nx);
  k[1] = std::size_t(row % ny);
  k[2] = std::size_t(row / ny);
}

}  // namespace

void quantizeCellBox(const TopBinning& in, const CellBoxFrame& frame, std::size_t c, const Box& box, GridTopCell& tc) {
  std::size_t k[3];
  if (c <= 0xffffffffu)
    cellCoordinates<std::uint32_t>(c, in.res, k);
  else
    cellCoordinates<std::size_t>(c, in.res, k);
  for (int a = 0; a < 3; ++a) {
    const double frameLo = in.lo[a] + double(k[a]) * in.cellSize[a] - frame.growth[a];
    // Outwards: the lower bound down to a step, the upper one up; the frame clips both.
    tc.box[a] = stepsBelow((box.lo[a] - frameLo) / frame.step[a]);
    tc.box[3 + a] = stepsAbove((box.hi[a] - frameLo) / frame.step[a]);
  }
}

}  // namespace raygrid
