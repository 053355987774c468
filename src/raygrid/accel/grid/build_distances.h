// Distances from every top-level cell to the nearest occupied one ahead of it, one field per
// octant of ray directions: what the walk leaps through empty space by. Private to the accel layer.
#pragma once

#include <cstdint>
#include <vector>

#include "raygrid/accel/grid/grid.h"

namespace raygrid {

// The octant of a direction: bit a set when its component a is negative (a zero component
// counts as positive: the walk never moves along that axis, so either side serves).
inline int directionOctant(double dx, double dy, double dz) { return (dx < 0) | ((dy < 0) << 1) | ((dz < 0) << 2); }

// For each octant o (8 fields of cellCount bytes, octant-major) and cell c: 0 when c is occupied,
// else the smallest k such that the cube of cells from c to c + k·s (s the octant's signs)
// holds an occupied cell, at most 255 (also when there is none). A ray in c going into octant o
// stays in cells that are all empty until it leaves the cube from c to c + (k − 1)·s.
BulkVector<std::uint8_t> octantDistances(GridResolution res, const BulkVector<std::uint8_t>& occupied);

}  // namespace raygrid
