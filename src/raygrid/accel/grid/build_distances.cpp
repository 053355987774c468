// The octant distance fields: one backwards raster pass per octant over the 7 neighbours ahead.
#include "raygrid/accel/grid/build_distances.h"

#include <algorithm>
#include <cstddef>

#include <tbb/parallel_for.h>

namespace raygrid {

namespace {

// The cube from c to c + k·s is c itself and the cubes from each of c's 7 neighbours ahead
// (c + e·s, e ∈ {0, 1}³ \ {0}) to k − 1 beyond them, so D(c) = 1 + the least D of those
// neighbours, and a pass from the far corner backwards meets every neighbour finished. Per row,
// the six neighbours in the row and plane ahead are done first, across the row at once (a
// vectorizable minimum); the one neighbour in the same row then runs along it.
void fillOctant(GridResolution res, const std::uint8_t* occupied, int octant, std::uint8_t* d) {
  const int n[3] = {res.nx, res.ny, res.nz};
  const int s[3] = {octant & 1 ? -1 : 1, octant & 2 ? -1 : 1, octant & 4 ? -1 : 1};
  const std::size_t nx = std::size_t(n[0]), plane = nx * std::size_t(n[1]);
  // A row beyond the grid reads as 255 throughout; `least` is padded with 255 on the side beyond
  // the grid along x, so x and x + s[0] are both read without a bounds check.
  const std::vector<std::uint8_t> beyond(nx, 255);
  std::vector<std::uint8_t> least(nx + 1, 255), own(nx);
  const std::size_t pad = s[0] > 0 ? 0 : 1;
  for (int zi = 0; zi < n[2]; ++zi) {
    const int z = s[2] > 0 ? n[2] - 1 - zi : zi;
    const int zNext = z + s[2];
    const bool hasZ = zNext >= 0 && zNext < n[2];
    for (int yi = 0; yi < n[1]; ++yi) {
      const int y = s[1] > 0 ? n[1] - 1 - yi : yi;
      const int yNext = y + s[1];
      const bool hasY = yNext >= 0 && yNext < n[1];
      const std::uint8_t* rowY = hasY ? d + std::size_t(z) * plane + std::size_t(yNext) * nx : beyond.data();
      const std::uint8_t* rowZ = hasZ ? d + std::size_t(zNext) * plane + std::size_t(y) * nx : beyond.data();
      const std::uint8_t* rowYZ =
          hasY && hasZ ? d + std::size_t(zNext) * plane + std::size_t(yNext) * nx : beyond.data();
      // The three neighbour rows' least per x, then with x + s[0]'s: the six neighbours ahead
      // outside the row. A cell's own candidate is 1 more (0 if occupied, at most 255).
      std::uint8_t* leastAt = least.data() + pad;
      for (std::size_t x = 0; x < nx; ++x) leastAt[x] = std::min({rowY[x], rowZ[x], rowYZ[x]});
      const std::uint8_t* occ = occupied + std::size_t(z) * plane + std::size_t(y) * nx;
      const std::uint8_t* leastNext = s[0] > 0 ? leastAt + 1 : leastAt - 1;
      for (std::size_t x = 0; x < nx; ++x) {
        const std::uint8_t ahead = std::min(leastAt[x], leastNext[x]);
        own[x] = occ[x] ? 0 : std::uint8_t(std::min<int>(ahead, 254) + 1);
      }
      // Along the row: D(x) = min(own(x), D(x + s[0]) + 1), which stays within 255 since own does.
      std::uint8_t* row = d + std::size_t(z) * plane + std::size_t(y) * nx;
      int inRow = 255;
      if (s[0] > 0)
        for (std::size_t x = nx; x-- > 0;) row[x] = std::uint8_t(inRow = std::min<int>(own[x], inRow + 1));
      else
        for (std::size_t x = 0; x < nx; ++x) row[x] = std::uint8_t(inRow = std::min<int>(own[x], inRow + 1));
    }
  }
}

}  // namespace

BulkVector<std::uint8_t> octantDistances(GridResolution res, const BulkVector<std::uint8_t>& occupied) {
  const std::size_t cells = std::size_t(res.nx) * std::size_t(res.ny) * std::size_t(res.nz);
  BulkVector<std::uint8_t> d(8 * cells);  // every byte written below
  tbb::parallel_for(0, 8, [&](int octant) { fillOctant(res, occupied.data(), octant, d.data() + octant * cells); });
  return d;
}

}  // namespace raygrid
