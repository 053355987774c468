// Grid construction: bounds with a cushion, the resolution, then a counting pass and a fill
// pass over the primitives (linear in the number of references), with exact overlap tests.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "raygrid/accel/grid.h"
#include "raygrid/accel/grid_overlap.h"

namespace raygrid {

namespace {

double maxAbs(const Vec3& v) { return maxComponent(vabs(v)); }

std::string mib(double bytes) { return fmt::format("{:.1f} MiB", bytes / (1024.0 * 1024.0)); }

// Maps primitives to the cells they overlap. Cells are tested grown by a margin so that
// rounding in the overlap tests, in the hit routines and in the DDA's cell boundaries can never
// leave a primitive out of a cell the ray's computed hit lies in: the margin is a millionth of
// a cell plus 1e-11 of the coordinates' magnitude, thousands of times the rounding error of
// either, and costs only the rare extra reference for a primitive within it of a cell boundary.
class Binner {
 public:
  Binner(const Box& bounds, GridResolution res) : m_lo(bounds.lo), m_n{res.nx, res.ny, res.nz} {
    const Vec3 size = bounds.size();
    for (int a = 0; a < 3; ++a) {
      m_cell[a] = size[a] / m_n[a];
      m_inv[a] = m_n[a] / size[a];
    }
    m_magnitude = std::max(maxAbs(bounds.lo), maxAbs(bounds.hi));
  }
  // A nested grid: cells computed as the walk computes them (grid_traverse.h), the margin's
  // magnitude that of the whole grid.
  Binner(const Vec3& lo, const Vec3& topCell, const Vec3& topInv, const std::uint8_t n[3], double magnitude)
      : m_lo(lo), m_n{n[0], n[1], n[2]}, m_magnitude(magnitude) {
    for (int a = 0; a < 3; ++a) {
      m_cell[a] = topCell[a] / m_n[a];
      m_inv[a] = m_n[a] * topInv[a];
    }
  }
  double magnitude() const { return m_magnitude; }
  // How many cells the box touches, grown by the margin as the binning grows it.
  std::size_t boxCells(const Box& box) const {
    if (!isFinite(box.lo) || !isFinite(box.hi)) return 0;
    int lo[3], hi[3];
    return range(box, marginFor(std::max(maxAbs(box.lo), maxAbs(box.hi))), lo, hi);
  }

  // Calls emit(linear cell index) once for every cell the triangle overlaps.
  template <class Emit>
  void triangle(const Triangle& t, Emit&& emit) const {
    const Vec3 a = t.vertex(0), b = t.vertex(1), c = t.vertex(2);
    Box box = t.bounds();
    if (!isFinite(box.lo) || !isFinite(box.hi)) return;  // NaN or infinite: never hit
    const Vec3 margin = marginFor(std::max(maxAbs(box.lo), maxAbs(box.hi)));
    int lo[3], hi[3];
    if (range(box, margin, lo, hi) == 1) {
      emit(linear(lo[0], lo[1], lo[2]));
      return;
    }
    const Vec3 half = m_cell * 0.5 + margin;
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x)
          if (triangleOverlapsBoxSat(a, b, c, centre(x, y, z), half)) emit(linear(x, y, z));
  }

  template <class Emit>
  void sphere(const Sphere& s, Emit&& emit) const {
    const Box box = s.bounds();
    if (!isFinite(box.lo) || !isFinite(box.hi) || !std::isfinite(s.radius)) return;
    const Vec3 margin = marginFor(std::max(maxAbs(box.lo), maxAbs(box.hi)));
    int lo[3], hi[3];
    if (range(box, margin, lo, hi) == 1) {
      emit(linear(lo[0], lo[1], lo[2]));
      return;
    }
    const double radius = boundingRadius(s);
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          const Vec3 c = centre(x, y, z);
          const Box cellBox{c - m_cell * 0.5 - margin, c + m_cell * 0.5 + margin};
          if (sphereOverlapsBox(s.center, radius, cellBox)) emit(linear(x, y, z));
        }
  }

 private:
  Vec3 marginFor(double primMagnitude) const {
    const double absolute = 1e-11 * std::max(m_magnitude, primMagnitude);
    return m_cell * 1e-6 + Vec3(absolute);
  }

  // Cells overlapping the grown box, clamped to the grid; returns how many.
  std::size_t range(const Box& box, const Vec3& margin, int lo[3], int hi[3]) const {
    std::size_t count = 1;
    for (int a = 0; a < 3; ++a) {
      lo[a] = index(box.lo[a] - margin[a], a);
      hi[a] = index(box.hi[a] + margin[a], a);
      count *= std::size_t(hi[a] - lo[a] + 1);
    }
    return count;
  }
  int index(double coord, int a) const {
    const double f = std::floor((coord - m_lo[a]) * m_inv[a]);
    return int(std::clamp(f, 0.0, double(m_n[a] - 1)));
  }
  Vec3 centre(int x, int y, int z) const {
    return {m_lo.x + (x + 0.5) * m_cell.x, m_lo.y + (y + 0.5) * m_cell.y, m_lo.z + (z + 0.5) * m_cell.z};
  }
  std::size_t linear(int x, int y, int z) const {
    return (std::size_t(z) * m_n[1] + std::size_t(y)) * m_n[0] + std::size_t(x);
  }

  Vec3 m_lo, m_cell, m_inv;
  int m_n[3];
  double m_magnitude = 0;
};

constexpr std::uint8_t kInGrid = 0, kMultiCell = 1, kOutlier = 2;
constexpr std::size_t kMaxNestedGrowth = 16;
constexpr std::size_t kPrimGrain = 2048;  // primitives per task: small scenes stay on one thread

double surfaceArea(const Box& b) {
  const Vec3 s = b.size();
  return 2 * (s.x * s.y + s.y * s.z + s.z * s.x);
}

// The "teapot in a stadium": a few primitives (a floor polygon) far larger than the rest
// stretch the grid over empty space, and the object that matters lands in a handful of cells.
// Such outliers are kept out of the grid and tested on every ray, like planes. Candidates are
// the kMaxOutliers largest primitives (by bounding-box extent), only in scenes of at least
// kMinPrimsPerOutlier primitives per candidate. Taking them back from the smallest up, a
// candidate rejoins the grid when it grows the box's surface area by less than half; the rest
// are outliers, provided that removing them at least halves the area.
constexpr std::size_t kMaxOutliers = 16, kMinPrimsPerOutlier = 64;

template <class PrimBox>
std::vector<std::uint32_t> chooseOutliers(std::size_t count, PrimBox&& primBox, std::vector<std::uint8_t>& role) {
  const std::size_t k = std::min(kMaxOutliers, count / kMinPrimsPerOutlier);
  if (k == 0) return {};
  auto extent = [&](std::size_t i) {
    const Box b = primBox(i);
    const double e = maxComponent(b.size());
    return std::isfinite(e) ? e : -1.0;
  };
  std::vector<std::pair<double, std::uint32_t>> order;  // (extent, index), largest first
  order.reserve(count);
  for (std::size_t i = 0; i < count; ++i) order.emplace_back(extent(i), std::uint32_t(i));
  std::nth_element(order.begin(), order.begin() + std::ptrdiff_t(k - 1), order.end(), std::greater<>());
  order.resize(k);
  std::sort(order.begin(), order.end());  // smallest candidate first
  for (const auto& [e, i] : order) role[i] = kOutlier;
  Box core;
  for (std::size_t i = 0; i < count; ++i) {
    const Box b = primBox(i);
    if (role[i] != kOutlier && isFinite(b.lo) && isFinite(b.hi)) core.extend(b);
  }
  Box all = core;
  std::vector<std::uint32_t> outliers;
  for (const auto& [e, i] : order) {
    const Box b = primBox(i);
    if (e < 0) {
      role[i] = kInGrid;  // non-finite: the binner skips it, and it can never be hit
      continue;
    }
    Box grown = core;
    grown.extend(b);
    all.extend(b);
    if (!core.empty() && surfaceArea(grown) <= 1.5 * surfaceArea(core)) {
      core = grown;
      role[i] = kInGrid;
    } else {
      outliers.push_back(i);
    }
  }
  if (outliers.empty() || core.empty() || !(surfaceArea(core) <= 0.5 * surfaceArea(all))) {
    for (std::uint32_t i : outliers) role[i] = kInGrid;
    return {};
  }
  std::sort(outliers.begin(), outliers.end());
  return outliers;
}

// Per cell, the Chebyshev distance in cells to the nearest occupied one, 0 for an occupied cell,
// capped at 255 (also when there is none). Two raster passes over the 26-neighbourhood (13
// neighbours each way) give it exactly: every cell at distance d has a neighbour at d − 1 that
// one of the two passes has already finished.
template <class Occupied>
std::vector<std::uint8_t> chebyshevDistance(GridResolution res, Occupied&& occupied) {
  const int nx = res.nx, ny = res.ny, nz = res.nz;
  const std::size_t cells = std::size_t(nx) * ny * nz;
  std::vector<std::uint8_t> d(cells);
  for (std::size_t c = 0; c < cells; ++c) d[c] = occupied(c) ? 0 : 255;
  auto at = [&](int x, int y, int z) -> std::uint8_t& {
    return d[(std::size_t(z) * ny + std::size_t(y)) * nx + std::size_t(x)];
  };
  auto relax = [&](int x, int y, int z, int sign) {
    std::uint8_t& here = at(x, y, z);
    if (here == 0) return;
    int best = here;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          // Only the neighbours the pass has already visited: before this cell in raster order.
          const int order = dz != 0 ? dz : (dy != 0 ? dy : dx);
          if (order * sign >= 0) continue;
          const int X = x + dx, Y = y + dy, Z = z + dz;
          if (X < 0 || Y < 0 || Z < 0 || X >= nx || Y >= ny || Z >= nz) continue;
          best = std::min(best, at(X, Y, Z) + 1);
        }
    here = std::uint8_t(std::min(best, 255));
  };
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) relax(x, y, z, 1);
  for (int z = nz - 1; z >= 0; --z)
    for (int y = ny - 1; y >= 0; --y)
      for (int x = nx - 1; x >= 0; --x) relax(x, y, z, -1);
  return d;
}

[[noreturn]] void refuse(GridResolution res, double cells, double refs, bool atLeast, std::size_t limit) {
  throw std::runtime_error(
      fmt::format("grid resolution {} needs {}{} ({:.0f} cells, {:.0f} references), over the memory limit of {}; "
                  "choose a coarser resolution or raise the limit (raygrid --grid-memory MiB)",
                  res.str(), atLeast ? "at least " : "",
                  mib(double(twoLevelMemoryBytes(std::size_t(cells), std::size_t(cells), std::size_t(refs)))), cells,
                  refs, mib(double(limit))));
}

}  // namespace

void Grid::build(std::span<const Triangle> triangles, std::span<const Sphere> spheres, const GridSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  if (triangles.size() > gridref::kMaxIndex || spheres.size() > gridref::kMaxIndex)
    throw std::runtime_error(fmt::format("grid: {} triangles and {} spheres; at most {} of each can be referenced",
                                         triangles.size(), spheres.size(), gridref::kMaxIndex));
  const std::size_t nt = triangles.size();
  auto primBox = [&](std::size_t i) { return i < nt ? triangles[i].bounds() : spheres[i - nt].bounds(); };
  // Per primitive: kInGrid, kMultiCell (set by the count pass) or kOutlier.
  std::vector<std::uint8_t> role(nt + spheres.size(), kInGrid);
  std::vector<std::uint32_t> outliers = chooseOutliers(role.size(), primBox, role);
  for (std::uint32_t& o : outliers) o = o < nt ? o : (gridref::kSphereBit | std::uint32_t(o - nt));
  Box primitives;
  for (std::size_t i = 0; i < role.size(); ++i) {
    const Box b = primBox(i);
    if (role[i] != kOutlier && isFinite(b.lo) && isFinite(b.hi)) primitives.extend(b);
  }
  const Box bounds = cushionedBounds(primitives);

  GridResolution res{1, 1, 1};
  if (!bounds.empty()) {
    const std::size_t count = role.size() - outliers.size();
    if (settings.resolution.isAuto()) {
      // Auto never refuses: it lowers λ until the cells alone take at most half the limit.
      double lambda = settings.lambda > 0 ? settings.lambda : kAutoLambda;
      res = autoResolution(bounds, count, lambda);
      while (lambda > 1e-3 &&
             twoLevelMemoryBytes(std::size_t(res.nx) * res.ny * res.nz, 0, 0) > settings.memoryLimitBytes / 2) {
        lambda /= 2;
        res = autoResolution(bounds, count, lambda);
      }
    } else {
      res = settings.resolution;
      if (res.nx <= 0 || res.ny <= 0 || res.nz <= 0)
        throw std::runtime_error(fmt::format("grid resolution {}: every axis needs at least one cell", res.str()));
    }
  }
  const double cellsEstimate = double(res.nx) * res.ny * res.nz;
  if (cellsEstimate * 9 > double(settings.memoryLimitBytes))
    refuse(res, cellsEstimate, 0, true, settings.memoryLimitBytes);

  const Vec3 size = bounds.empty() ? Vec3(1) : bounds.size();
  Vec3 cellSize, invCellSize;
  for (int a = 0; a < 3; ++a) {
    const int n = a == 0 ? res.nx : (a == 1 ? res.ny : res.nz);
    cellSize[a] = size[a] / n;
    invCellSize[a] = n / size[a];
  }
  std::vector<std::uint8_t> distance;
  std::vector<TopCell> top;
  std::vector<std::uint32_t> leafOffsets;
  std::vector<std::uint32_t> leafRefs;
  std::size_t multiCell = 0, topRefs = 0, maxTopRefs = 0, nestedGrids = 0;
  if (!bounds.empty()) {
    std::vector<std::uint32_t> offsets;
    std::vector<std::uint32_t> refs;
    const std::size_t cells = std::size_t(res.nx) * res.ny * res.nz;
    const Binner binner(bounds, res);
    offsets.assign(cells + 1, 0);
    // Both passes run over the primitives in parallel; cells are shared, so their counters are
    // updated atomically, and each cell's references are sorted afterwards, which makes the
    // grid independent of the thread count.
    auto bin = [&](std::size_t i, auto&& emit) {
      if (i < nt)
        binner.triangle(triangles[i], emit);
      else
        binner.sphere(spheres[i - nt], emit);
    };
    const tbb::blocked_range<std::size_t> prims(0, role.size(), kPrimGrain);
    // Count pass: per-cell counts, and which primitives span several cells (only those need
    // the traversal's mailbox).
    std::atomic<std::size_t> total{0}, multi{0};
    const std::size_t refLimit = std::min<std::size_t>(
        (settings.memoryLimitBytes - std::min(settings.memoryLimitBytes, twoLevelMemoryBytes(cells, cells, 0))) /
            sizeof(std::uint32_t),
        0xffffffffu);
    tbb::parallel_for(prims, [&](const tbb::blocked_range<std::size_t>& range) {
      std::size_t localTotal = 0, localMulti = 0;
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        if (role[i] == kOutlier) continue;
        std::size_t n = 0;
        bin(i, [&](std::size_t c) {
          std::atomic_ref<std::uint32_t>(offsets[c]).fetch_add(1, std::memory_order_relaxed);
          ++n;
        });
        if (n > 1) {
          role[i] = kMultiCell;
          ++localMulti;
        }
        localTotal += n;
        const std::size_t sofar = total.load(std::memory_order_relaxed) + localTotal;
        if (sofar > refLimit) {
          if (sofar > 0xffffffffu && twoLevelMemoryBytes(cells, cells, sofar) <= settings.memoryLimitBytes)
            throw std::runtime_error(fmt::format("grid resolution {}: more than 2^32 references", res.str()));
          refuse(res, double(cells), double(sofar), true, settings.memoryLimitBytes);
        }
      }
      total += localTotal;
      multi += localMulti;
    });
    multiCell = multi;
    // Offsets become the end of each cell; the fill pass decrements them, which leaves every
    // cell's start in place.
    std::uint32_t running = 0;
    for (std::size_t c = 0; c < cells; ++c) offsets[c] = running += offsets[c];
    offsets[cells] = running;
    refs.resize(total);
    tbb::parallel_for(prims, [&](const tbb::blocked_range<std::size_t>& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        if (role[i] == kOutlier) continue;
        const std::uint32_t multiBit = role[i] == kMultiCell ? gridref::kMultiCellBit : 0;
        const std::uint32_t ref =
            i < nt ? (multiBit | std::uint32_t(i)) : (gridref::kSphereBit | multiBit | std::uint32_t(i - nt));
        bin(i, [&](std::size_t c) {
          refs[std::atomic_ref<std::uint32_t>(offsets[c]).fetch_sub(1, std::memory_order_relaxed) - 1] = ref;
        });
      }
    });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 4096),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t c = range.begin(); c != range.end(); ++c)
                          std::sort(refs.begin() + offsets[c], refs.begin() + offsets[c + 1],
                                    [](std::uint32_t x, std::uint32_t y) { return gridref::key(x) < gridref::key(y); });
                      });
    distance = chebyshevDistance(res, [&](std::size_t c) { return offsets[c + 1] > offsets[c]; });
    topRefs = refs.size();
    for (std::size_t c = 0; c < cells; ++c) maxTopRefs = std::max<std::size_t>(maxTopRefs, offsets[c + 1] - offsets[c]);

    // The nested level, from the top cells' references: a crowded cell gets a grid of its own,
    // binned with the same exact tests and a margin relative to its own cells. Returns false,
    // building nothing, when the leaves would not fit in the memory limit; then the top cells
    // serve as the leaves (a flat grid), which fits, since the top level alone was checked.
    // A top cell's corner exactly as the walk computes it.
    auto cellCorner = [&](std::size_t c) {
      const std::size_t cx = c % std::size_t(res.nx), cy = c / std::size_t(res.nx) % std::size_t(res.ny),
                        cz = c / (std::size_t(res.nx) * std::size_t(res.ny));
      return Vec3{bounds.lo.x + double(cx) * cellSize.x, bounds.lo.y + double(cy) * cellSize.y,
                  bounds.lo.z + double(cz) * cellSize.z};
    };
    // Long primitives (the thin facets of a tessellated cylinder) lie in many nested cells each.
    // A nested grid whose references, counted by their bounding boxes, would pass
    // kMaxNestedGrowth times the cell's own is coarsened, every axis halved, until it does not:
    // on rings_size7 the uncapped grids took 7 references per top-level one, 150 MiB and a 5.5 s
    // build; capped at 16, 2.2 references, 45 MiB and 1.3 s, for 15 % slower rays (docs/grid.md).
    auto capNestedGrowth = [&](std::size_t c, GridResolution sub) {
      const std::size_t n = offsets[c + 1] - offsets[c];
      const Vec3 lo = cellCorner(c);
      while (std::size_t(sub.nx) * sub.ny * sub.nz > 1) {
        const std::uint8_t nn[3] = {std::uint8_t(sub.nx), std::uint8_t(sub.ny), std::uint8_t(sub.nz)};
        const Binner nested(lo, cellSize, invCellSize, nn, binner.magnitude());
        std::size_t estimate = 0;
        for (std::uint32_t i = offsets[c]; i < offsets[c + 1]; ++i) {
          const std::uint32_t ref = refs[i], index = ref & gridref::kIndexMask;
          estimate += nested.boxCells(ref & gridref::kSphereBit ? spheres[index].bounds() : triangles[index].bounds());
        }
        if (estimate <= kMaxNestedGrowth * n) break;
        sub = {(sub.nx + 1) / 2, (sub.ny + 1) / 2, (sub.nz + 1) / 2};
      }
      return sub;
    };
    auto makeLeaves = [&](bool nest) {
      top.assign(cells, TopCell{});
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, cells, 4096), [&](const tbb::blocked_range<std::size_t>& range) {
            for (std::size_t c = range.begin(); c != range.end(); ++c) {
              const std::size_t n = offsets[c + 1] - offsets[c];
              if (n == 0) continue;
              GridResolution sub{1, 1, 1};
              if (nest && n > settings.nestThreshold)
                sub = capNestedGrowth(
                    c, autoResolution(Box{Vec3(0), cellSize}, n, settings.nestedLambda, kMaxNestedPerAxis));
              top[c].n[0] = std::uint8_t(sub.nx);
              top[c].n[1] = std::uint8_t(sub.ny);
              top[c].n[2] = std::uint8_t(sub.nz);
            }
          });
      std::size_t leaves = 0;
      std::vector<std::uint32_t> nestedCells;
      for (std::size_t c = 0; c < cells; ++c) {
        const std::size_t n = std::size_t(top[c].n[0]) * top[c].n[1] * top[c].n[2];
        top[c].firstLeaf = std::uint32_t(leaves);
        leaves += n;
        if (n > 1) nestedCells.push_back(std::uint32_t(c));
        if (leaves >= 0xffffffffu)
          throw std::runtime_error(fmt::format("grid resolution {}: more than 2^32 cells", res.str()));
      }
      if (twoLevelMemoryBytes(cells, leaves, refs.size()) > settings.memoryLimitBytes) return false;
      nestedGrids = nestedCells.size();
      leafOffsets.assign(leaves + 1, 0);
      std::vector<std::vector<std::uint32_t>> nestedRefs(nestedCells.size());
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, nestedCells.size(), 16),
          [&](const tbb::blocked_range<std::size_t>& range) {
            std::vector<std::pair<std::uint32_t, std::uint32_t>> binned;  // (leaf in this grid, reference)
            std::vector<std::uint32_t> hit, start;
            for (std::size_t k = range.begin(); k != range.end(); ++k) {
              const std::size_t c = nestedCells[k];
              const TopCell& tc = top[c];
              const Binner sub(cellCorner(c), cellSize, invCellSize, tc.n, binner.magnitude());
              binned.clear();
              for (std::uint32_t i = offsets[c]; i < offsets[c + 1]; ++i) {
                const std::uint32_t ref = refs[i], index = ref & gridref::kIndexMask;
                hit.clear();
                auto emit = [&](std::size_t l) { hit.push_back(std::uint32_t(l)); };
                if (ref & gridref::kSphereBit)
                  sub.sphere(spheres[index], emit);
                else
                  sub.triangle(triangles[index], emit);
                // Multi-cell now means in more than one leaf: several top cells, or several of these.
                const std::uint32_t leafRef = hit.size() > 1 ? (ref | gridref::kMultiCellBit) : ref;
                for (std::uint32_t l : hit) binned.emplace_back(l, leafRef);
              }
              // A stable counting sort by leaf keeps each leaf's references in key order.
              const std::size_t n = std::size_t(tc.n[0]) * tc.n[1] * tc.n[2];
              start.assign(n + 1, 0);
              for (const auto& [l, ref] : binned) ++start[l + 1];
              for (std::size_t l = 0; l < n; ++l) {
                leafOffsets[tc.firstLeaf + l] = start[l + 1];
                start[l + 1] += start[l];
              }
              std::vector<std::uint32_t>& out = nestedRefs[k];
              out.resize(binned.size());
              for (const auto& [l, ref] : binned) out[start[l]++] = ref;
            }
          });
      for (std::size_t c = 0; c < cells; ++c)
        if (top[c].n[0] == 1 && top[c].n[1] == 1 && top[c].n[2] == 1)
          leafOffsets[top[c].firstLeaf] = offsets[c + 1] - offsets[c];
      // Counts become start offsets.
      std::size_t leafTotal = 0;
      for (std::size_t l = 0; l < leaves; ++l) {
        const std::size_t n = leafOffsets[l];
        leafOffsets[l] = std::uint32_t(leafTotal);
        leafTotal += n;
        if (leafTotal > 0xffffffffu)
          throw std::runtime_error(fmt::format("grid resolution {}: more than 2^32 references", res.str()));
      }
      leafOffsets[leaves] = std::uint32_t(leafTotal);
      if (twoLevelMemoryBytes(cells, leaves, leafTotal) > settings.memoryLimitBytes) return false;
      leafRefs.resize(leafTotal);
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 4096),
                        [&](const tbb::blocked_range<std::size_t>& range) {
                          for (std::size_t c = range.begin(); c != range.end(); ++c)
                            if (top[c].n[0] == 1 && top[c].n[1] == 1 && top[c].n[2] == 1)
                              std::copy(refs.begin() + offsets[c], refs.begin() + offsets[c + 1],
                                        leafRefs.begin() + leafOffsets[top[c].firstLeaf]);
                        });
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nestedCells.size(), 64),
                        [&](const tbb::blocked_range<std::size_t>& range) {
                          for (std::size_t k = range.begin(); k != range.end(); ++k)
                            std::copy(nestedRefs[k].begin(), nestedRefs[k].end(),
                                      leafRefs.begin() + leafOffsets[top[nestedCells[k]].firstLeaf]);
                        });
      return true;
    };
    const bool nest = settings.nestedLambda > 0;
    if (!makeLeaves(nest) && !(nest && makeLeaves(false)))
      refuse(res, double(cells), double(refs.size()), false, settings.memoryLimitBytes);
  } else {
    top.assign(1, TopCell{});
    distance.assign(1, 1);
    leafOffsets.assign(1, 0);
  }

  // Commit only now, so that a refused build leaves the grid as it was.
  m_triangles = triangles;
  m_spheres = spheres;
  m_res = res;
  m_bounds = bounds;
  m_cellSize = cellSize;
  m_invCellSize = invCellSize;
  m_distance = std::move(distance);
  m_top = std::move(top);
  m_leafOffsets = std::move(leafOffsets);
  m_leafRefs = std::move(leafRefs);
  m_nestedGrids = nestedGrids;
  m_topRefs = topRefs;
  m_maxTopRefs = maxTopRefs;
  m_outliers = std::move(outliers);
  m_multiCellPrims = multiCell;
  m_buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace raygrid
