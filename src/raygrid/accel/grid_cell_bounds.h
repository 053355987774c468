// The box each occupied top cell's primitives take up within it, in bytes: what lets a ray skip the
// tests of a cell it crosses only where nothing is. Private to the accel layer.
#pragma once

#include <vector>

#include "raygrid/accel/grid.h"
#include "raygrid/accel/grid_nested.h"

namespace raygrid {

// The frame a top cell's box is quantized in: the cell grown on each side by `growth` (a 256th
// of a cell plus twice the binning margin, so that a primitive the binner put in the cell because
// it lies within the margin outside still fits), split into 255 steps of `step`.
struct CellBoxFrame {
  Vec3 growth, step;
};
CellBoxFrame cellBoxFrame(const Vec3& cellSize, double magnitude);

// Sets top[c].box for every occupied top cell c of `in`: the union of its primitives' bounding
// boxes, grown by the binning margin, clipped to the frame, rounded outwards to the steps.
void boundTopCells(const TopBinning& in, const CellBoxFrame& frame, BulkVector<GridTopCell>& top);

}  // namespace raygrid
