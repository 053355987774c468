// The box each occupied top cell's primitives take up within it, in bytes: what lets a ray skip the
// tests of a cell it crosses only where nothing is. Private to the accel layer.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "raygrid/accel/grid/build_nested.h"
#include "raygrid/accel/grid/grid.h"

namespace raygrid {

// The frame a top cell's box is quantized in: the cell grown on each side by `growth` (a 256th
// of a cell plus twice the binning margin, so that a primitive the binner put in the cell because
// it lies within the margin outside still fits), split into 255 steps of `step`.
struct CellBoxFrame {
  Vec3 growth, step;
};
CellBoxFrame cellBoxFrame(const Vec3& cellSize, double magnitude);

// The binner's margin (build_binner.h) for any primitive inside the grid: a millionth of a cell
// plus 1e-11 of the coordinates' magnitude, which bounds every in-grid primitive's own. A cell's
// box is the union of its primitives' bounding boxes grown by it.
inline Vec3 cellBoxMargin(const Vec3& cellSize, double magnitude) { return cellSize * 1e-6 + Vec3(1e-11 * magnitude); }

// A bound's position in steps of the frame rounded down, and up, clipped to the frame's 0–255:
// clipped first, where truncation is the floor (and one more for a fraction the ceiling), so the
// same bytes as clipping std::floor and std::ceil, without their dozen instructions each (no
// SSE4.1).
inline std::uint8_t stepsBelow(double steps) { return std::uint8_t(int(std::clamp(steps, 0.0, 255.0))); }
inline std::uint8_t stepsAbove(double steps) {
  const double clipped = std::clamp(steps, 0.0, 255.0);
  const int below = int(clipped);
  return std::uint8_t(below + (double(below) < clipped));
}

// Sets tc.box for top cell c of `in` from `box`, the union of its primitives' grown boxes:
// clipped to the frame, rounded outwards to the steps.
void quantizeCellBox(const TopBinning& in, const CellBoxFrame& frame, std::size_t c, const Box& box, GridTopCell& tc);

}  // namespace raygrid
