// The octant distance fields: one backwards raster pass per octant over the 7 neighbours ahead.
#include "raygrid/accel/grid/build_distances.h"

#include <emmintrin.h>

#include <algorithm>
#include <cstddef>
#include <vector>

#include <tbb/parallel_for.h>

namespace raygrid {

namespace {

// Calls lanes(x) for x = 0, 16, 32, … and last for nx − 16, so that 16 bytes at a time cover
// [0, nx) without a scalar tail (most rows are shorter than a few lanes, and GCC's vectorized
// loops finished them one byte at a time): the last lanes may redo some of the ones before, so
// they must give the same bytes twice. Needs nx ≥ 16.
template <class Lanes>
void inLanes(std::size_t nx, Lanes&& lanes) {
  std::size_t x = 0;
  for (; x + 16 <= nx; x += 16) lanes(x);
  if (x < nx) lanes(nx - 16);
}

__m128i load16(const std::uint8_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); }
void store16(std::uint8_t* p, __m128i v) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v); }

// The cube from c to c + k·s is c itself and the cubes from each of c's 7 neighbours ahead
// (c + e·s, e ∈ {0, 1}³ \ {0}) to k − 1 beyond them, so D(c) = 1 + the least D of those
// neighbours, and a pass from the far corner backwards meets every neighbour finished. The two
// neighbours in the plane ahead are taken first for the whole plane at once, then per row the
// six neighbours outside the row across it (vectorizable minima); the one neighbour in the same
// row then runs along it.
void fillOctant(GridResolution res, const std::uint8_t* occupied, int octant, std::uint8_t* d) {
  const int n[3] = {res.nx, res.ny, res.nz};
  const int s[3] = {octant & 1 ? -1 : 1, octant & 2 ? -1 : 1, octant & 4 ? -1 : 1};
  const std::size_t nx = std::size_t(n[0]), plane = nx * std::size_t(n[1]);
  // `ahead` holds per cell of the plane the least of its two neighbours in the plane ahead (z +
  // s[2]: y and y + s[1]), over the whole plane at once, since that plane is finished; a plane or
  // row beyond the grid reads as 255 throughout. `least` is padded with 255 on the side beyond the
  // grid along x, so x and x + s[0] are both read without a bounds check.
  const std::vector<std::uint8_t> beyond(nx, 255);
  std::vector<std::uint8_t> ahead(plane, 255), least(nx + 1, 255), own(nx);
  const std::size_t pad = s[0] > 0 ? 0 : 1;
  for (int zi = 0; zi < n[2]; ++zi) {
    const int z = s[2] > 0 ? n[2] - 1 - zi : zi;
    const int zNext = z + s[2];
    if (zNext >= 0 && zNext < n[2]) {
      // Row y's neighbour y + s[1] is `nx` further on or back; the edge row has none.
      const std::uint8_t* next = d + std::size_t(zNext) * plane;
      const std::size_t inner = plane - nx, first = s[1] > 0 ? 0 : nx, edge = s[1] > 0 ? inner : 0;
      const std::uint8_t* other = s[1] > 0 ? next + nx : next - nx;
      for (std::size_t i = first; i < first + inner; ++i) ahead[i] = std::min(next[i], other[i]);
      std::copy(next + edge, next + edge + nx, ahead.begin() + std::ptrdiff_t(edge));
    }
    for (int yi = 0; yi < n[1]; ++yi) {
      const int y = s[1] > 0 ? n[1] - 1 - yi : yi;
      const int yNext = y + s[1];
      const bool hasY = yNext >= 0 && yNext < n[1];
      const std::uint8_t* rowY = hasY ? d + std::size_t(z) * plane + std::size_t(yNext) * nx : beyond.data();
      const std::uint8_t* rowZ = ahead.data() + std::size_t(y) * nx;
      // The three neighbour rows' least per x, then with x + s[0]'s: the six neighbours ahead
      // outside the row. A cell's own candidate is 1 more (0 if occupied, at most 255).
      std::uint8_t* leastAt = least.data() + pad;
      const std::uint8_t* occ = occupied + std::size_t(z) * plane + std::size_t(y) * nx;
      const std::uint8_t* leastNext = s[0] > 0 ? leastAt + 1 : leastAt - 1;
      if (nx >= 16) {
        // The same minima in SSE2 bytes: an occupied cell's 0 by a mask of the empty ones.
        inLanes(nx, [&](std::size_t x) { store16(leastAt + x, _mm_min_epu8(load16(rowY + x), load16(rowZ + x))); });
        const __m128i cap = _mm_set1_epi8(char(254)), one = _mm_set1_epi8(1), zero = _mm_setzero_si128();
        inLanes(nx, [&](std::size_t x) {
          const __m128i a = _mm_min_epu8(_mm_min_epu8(load16(leastAt + x), load16(leastNext + x)), cap);
          store16(own.data() + x, _mm_and_si128(_mm_add_epi8(a, one), _mm_cmpeq_epi8(load16(occ + x), zero)));
        });
      } else {
        for (std::size_t x = 0; x < nx; ++x) leastAt[x] = std::min(rowY[x], rowZ[x]);
        for (std::size_t x = 0; x < nx; ++x) {
          const std::uint8_t a = std::min(leastAt[x], leastNext[x]);
          own[x] = occ[x] ? 0 : std::uint8_t(std::min<int>(a, 254) + 1);
        }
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
