// Grid construction: outliers, bounds with a cushion, the resolution, a counting pass and a fill
// pass over the primitives (linear in the number of references), the distance fields, then the
// nested level (build_nested.cpp).
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_scan.h>

#include "raygrid/accel/grid/build_binner.h"
#include "raygrid/accel/grid/build_cell_bounds.h"
#include "raygrid/accel/grid/build_cell_log.h"
#include "raygrid/accel/grid/build_distances.h"
#include "raygrid/accel/grid/build_nested.h"
#include "raygrid/accel/grid/grid.h"
#include "raygrid/accel/grid/leaf_blocks.h"

namespace raygrid {

namespace {

std::string mib(double bytes) { return fmt::format("{:.1f} MiB", bytes / (1024.0 * 1024.0)); }

// kNoCell: in the grid, but in no cell (a non-finite primitive), so not in the count pass's log.
constexpr std::uint8_t kInGrid = 0, kMultiCell = 1, kOutlier = 2, kNoCell = 3;
constexpr std::uint32_t kLastCell = 0x80000000u;  // in the log: the last cell of its primitive
constexpr std::size_t kPrimGrain = 1024;          // primitives per task: 2,328 make three (docs/grid.md)
constexpr std::size_t kCellGrain = 1 << 16;       // cells per task of the passes over the cells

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

// The box of the finite primitives i with keep(i), in parallel (a union: any split gives the same box).
template <class PrimBox, class Keep>
Box finiteBox(std::size_t count, const PrimBox& primBox, const Keep& keep) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, count, kPrimGrain), Box{},
      [&](const tbb::blocked_range<std::size_t>& range, Box box) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
          if (!keep(i)) continue;
          const Box b = primBox(i);
          if (isFinite(b.lo) && isFinite(b.hi)) box.extend(b);
        }
        return box;
      },
      [](Box x, const Box& y) {
        x.extend(y);
        return x;
      });
}

// The k largest (extent, index) pairs, ascending, with their boxes, and the box of the finite
// primitives seen but not kept: the same whatever the split, since the pairs are distinct and a
// box union is exact. Replaces a sort of all of them (and its 16 bytes a primitive of fresh
// memory), and a second pass over the primitives' boxes for the box without the candidates.
struct Largest {
  struct Entry {
    std::pair<double, std::uint32_t> key;
    Box box;
  };
  std::array<Entry, kMaxOutliers> v;
  std::size_t n = 0, k = 0;
  Box rest;
  void add(const std::pair<double, std::uint32_t>& p, const Box& box) {
    if (n < k) {
      v[n++] = {p, box};
      std::sort(v.begin(), v.begin() + std::ptrdiff_t(n), [](const Entry& x, const Entry& y) { return x.key < y.key; });
      return;
    }
    if (!(v[0].key < p)) {  // no larger than the smallest kept: most primitives stop here
      keepOut(box);
      return;
    }
    keepOut(v[0].box);
    v[0] = {p, box};
    for (std::size_t j = 0; j + 1 < n && v[j + 1].key < v[j].key; ++j) std::swap(v[j], v[j + 1]);
  }
  void keepOut(const Box& box) {
    if (isFinite(box.lo) && isFinite(box.hi)) rest.extend(box);
  }
};

// Returns the outliers; `inGrid` gets the box of the finite primitives that stay in the grid.
template <class PrimBox>
std::vector<std::uint32_t> chooseOutliers(std::size_t count, const PrimBox& primBox, std::vector<std::uint8_t>& role,
                                          Box& inGrid) {
  const std::size_t k = std::min(kMaxOutliers, count / kMinPrimsPerOutlier);
  if (k == 0) {
    inGrid = finiteBox(count, primBox, [](std::size_t) { return true; });
    return {};
  }
  auto extent = [](const Box& b) {
    const double e = maxComponent(b.size());
    return std::isfinite(e) ? e : -1.0;
  };
  Largest none;
  none.k = k;
  const Largest largest = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, count, kPrimGrain), none,
      [&](const tbb::blocked_range<std::size_t>& range, Largest top) {
        // Backwards: among equal extents the larger index ranks higher, so in a mesh of equal
        // triangles the first ones met are kept and the rest stop at the first comparison.
        for (std::size_t i = range.end(); i-- > range.begin();) {
          const Box b = primBox(i);
          top.add({extent(b), std::uint32_t(i)}, b);
        }
        return top;
      },
      [](Largest x, const Largest& y) {
        x.rest.extend(y.rest);
        for (std::size_t j = 0; j < y.n; ++j) x.add(y.v[j].key, y.v[j].box);
        return x;
      });
  const std::span<const Largest::Entry> order(largest.v.data(), largest.n);  // smallest first
  for (const Largest::Entry& candidate : order) role[candidate.key.second] = kOutlier;
  Box core = largest.rest;
  Box all = core, unranked;
  std::vector<std::uint32_t> outliers;
  for (const auto& [key, b] : order) {
    const auto [e, i] = key;
    if (e < 0) {
      role[i] = kInGrid;  // non-finite: the binner skips it, and it can never be hit
      // Finite corners but an extent that overflows: no part in the choice, but in the grid's box.
      if (isFinite(b.lo) && isFinite(b.hi)) unranked.extend(b);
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
    inGrid = all;
    inGrid.extend(unranked);
    return {};
  }
  inGrid = core;
  inGrid.extend(unranked);
  std::sort(outliers.begin(), outliers.end());
  return outliers;
}

// A grid over the memory limit: the automatic resolution answers it with a coarser grid.
struct MemoryRefusal : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void refuse(GridResolution res, double cells, double refs, bool atLeast, std::size_t limit) {
  throw MemoryRefusal(
      fmt::format("grid resolution {} needs {}{} ({:.0f} cells, {:.0f} references), over the memory limit of {}; "
                  "choose a coarser resolution or raise the limit (raygrid --grid-memory MiB)",
                  res.str(), atLeast ? "at least " : "",
                  mib(double(twoLevelMemoryBytes(std::size_t(cells), std::size_t(cells), std::size_t(refs)))), cells,
                  refs, mib(double(limit))));
}

// The grid's primitives under one index, triangles first and then spheres, as the top level's
// passes number them.
struct Primitives {
  std::span<const Triangle> triangles;
  std::span<const Sphere> spheres;

  std::size_t size() const { return triangles.size() + spheres.size(); }
  Box bounds(std::size_t i) const {
    const std::size_t nt = triangles.size();
    return i < nt ? triangleBox(triangles[i]) : sphereBox(spheres[i - nt]);
  }
  // Primitive i's reference; multiBit is gridref::kMultiCellBit or 0.
  std::uint32_t ref(std::size_t i, std::uint32_t multiBit) const {
    const std::size_t nt = triangles.size();
    return i < nt ? (multiBit | std::uint32_t(i)) : (gridref::kSphereBit | multiBit | std::uint32_t(i - nt));
  }
  // Calls emit(cell) for every cell of `binner` that primitive i overlaps.
  template <class Emit>
  void bin(const Binner& binner, std::size_t i, Emit& emit) const {
    const std::size_t nt = triangles.size();
    if (i < nt)
      binner.triangle(triangles[i], emit);
    else
      binner.sphere(spheres[i - nt], emit);
  }
};

void checkReferenceable(const Primitives& prims) {
  if (prims.triangles.size() > gridref::kMaxIndex || prims.spheres.size() > gridref::kMaxIndex)
    throw std::runtime_error(fmt::format("grid: {} triangles and {} spheres; at most {} of each can be referenced",
                                         prims.triangles.size(), prims.spheres.size(), gridref::kMaxIndex));
}

// The top level's resolution for `count` primitives in `bounds`: the one asked for, or the
// automatic rule's, whose λ is lowered until the cells alone take at most half the limit (and
// Grid::build halves it further when the references do not fit in the rest). Refuses one whose
// cells alone pass the limit.
GridResolution chooseResolution(const Box& bounds, std::size_t count, const GridSettings& settings) {
  GridResolution res{1, 1, 1};
  if (!bounds.empty()) {
    if (settings.resolution.isAuto()) {
      double lambda = settings.lambda > 0 ? settings.lambda : autoLambda(count);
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
  if (cellsEstimate * double(8 + sizeof(GridTopCell)) > double(settings.memoryLimitBytes))
    refuse(res, cellsEstimate, 0, true, settings.memoryLimitBytes);
  return res;
}

struct CellSize {
  Vec3 size, inverse;
};

// An empty grid's one cell is a unit cube.
CellSize cellSizes(const Box& bounds, GridResolution res) {
  const Vec3 size = bounds.empty() ? Vec3(1) : bounds.size();
  CellSize cell;
  for (int a = 0; a < 3; ++a) {
    const int n = a == 0 ? res.nx : (a == 1 ? res.ny : res.nz);
    cell.size[a] = size[a] / n;
    cell.inverse[a] = n / size[a];
  }
  return cell;
}

// Both passes over the primitives run in chunks of kPrimGrain, in parallel; cells are shared, so
// their counters are updated atomically, and each cell's references are sorted afterwards, which
// makes the grid independent of the thread count.
std::size_t chunkCount(std::size_t prims) { return (prims + kPrimGrain - 1) / kPrimGrain; }
std::pair<std::size_t, std::size_t> chunkRange(std::size_t j, std::size_t prims) {
  return {j * kPrimGrain, std::min(prims, (j + 1) * kPrimGrain)};
}

// What the count pass leaves the fill pass.
struct ReferenceCount {
  std::size_t total = 0, multiCell = 0;  // references; primitives in more than one cell
  // Per chunk, its primitives' cells, the last of each marked kLastCell, as stretches of the
  // arenas' blocks; with replay false, the fill pass bins again and reads none of it.
  std::vector<std::vector<std::span<const std::uint32_t>>> log;
  std::unique_ptr<tbb::enumerable_thread_specific<CellLogArena>> arenas =
      std::make_unique<tbb::enumerable_thread_specific<CellLogArena>>();
  bool replay = false;
};

// The count pass: per-cell counts into `counts` (cells + 1 zeros on entry), which primitives span
// several cells (only those need the traversal's mailbox) or none (role), and each primitive's
// cells logged, so that the fill pass replays the log instead of binning again: the overlap tests
// are most of either pass. Each chunk of primitives logs into its thread's arena, as long as it
// is: sizing shared stretches in advance would take a pass of its own over every primitive's box
// (docs/grid.md, "Build: levers tried"). When the log and the references together pass the
// references' share of the memory limit (huge boxes at a fine resolution), or the grid has more
// than 2^31 cells (bit 31 is the marker), the fill pass bins again instead. Refuses references
// past the memory limit.
void countReferences(const Primitives& prims, const Binner& binner, GridResolution res, std::size_t memoryLimit,
                     std::vector<std::uint8_t>& role, BulkVector<std::uint32_t>& counts, ReferenceCount& out) {
  const std::size_t cells = counts.size() - 1;
  std::atomic<std::size_t> total{0}, multi{0};
  const std::size_t refLimit = std::min<std::size_t>(
      (memoryLimit - std::min(memoryLimit, twoLevelMemoryBytes(cells, cells, 0))) / sizeof(std::uint32_t), 0xffffffffu);
  const std::size_t chunks = chunkCount(role.size());
  // The log holds an entry per reference, so it fits beside them while twice the references
  // counted so far do; that sum only grows, so a chunk that gives up knows the whole log
  // would not have fit either.
  out.log.resize(chunks);
  std::atomic<bool> logging{cells <= kLastCell};  // only ever cleared: then no chunk's log is read
  tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t j) {
    std::size_t localTotal = 0, localMulti = 0;
    bool logThis = logging.load(std::memory_order_relaxed);
    CellLogArena& chunkLog = out.arenas->local();
    if (logThis) chunkLog.begin(out.log[j]);
    for (auto [i, end] = chunkRange(j, role.size()); i != end; ++i) {
      if (role[i] == kOutlier) continue;
      std::size_t n = 0;
      auto count = [&](std::size_t c) {
        std::atomic_ref<std::uint32_t>(counts[c]).fetch_add(1, std::memory_order_relaxed);
        if (logThis) chunkLog.push(std::uint32_t(c));
        ++n;
      };
      prims.bin(binner, i, count);
      if (logThis && n > 0) chunkLog.back() |= kLastCell;
      if (n == 0) role[i] = kNoCell;
      if (n > 1) {
        role[i] = kMultiCell;
        ++localMulti;
      }
      localTotal += n;
      const std::size_t sofar = total.load(std::memory_order_relaxed) + localTotal;
      if (sofar > refLimit) {
        if (sofar > 0xffffffffu && twoLevelMemoryBytes(cells, cells, sofar) <= memoryLimit)
          throw std::runtime_error(fmt::format("grid resolution {}: more than 2^32 references", res.str()));
        refuse(res, double(cells), double(sofar), true, memoryLimit);
      }
      if (logThis && 2 * sofar > refLimit) {
        logThis = false;
        logging.store(false, std::memory_order_relaxed);
        chunkLog.end();
      }
    }
    if (logThis) chunkLog.end();
    total += localTotal;
    multi += localMulti;
    if (!logThis) logging.store(false, std::memory_order_relaxed);
  });
  out.total = total;
  out.multiCell = multi;
  out.replay = logging.load() && 2 * total <= refLimit;
  if (!out.replay) {
    out.log.clear();
    out.arenas.reset();
  }
}

// Per-cell counts become each cell's end, and the last entry the total: the fill pass decrements
// them, which leaves every cell's start in place. A parallel prefix sum (the count pass has
// checked that the total fits in 32 bits).
void countsToCellEnds(BulkVector<std::uint32_t>& offsets) {
  const std::size_t cells = offsets.size() - 1;
  const std::uint32_t total = tbb::parallel_scan(
      tbb::blocked_range<std::size_t>(0, cells, kCellGrain), std::uint32_t(0),
      [&](const tbb::blocked_range<std::size_t>& range, std::uint32_t running, bool final) {
        for (std::size_t c = range.begin(); c != range.end(); ++c) {
          running += offsets[c];
          if (final) offsets[c] = running;
        }
        return running;
      },
      [](std::uint32_t x, std::uint32_t y) { return x + y; });
  offsets[cells] = total;
}

// The fill pass: every primitive's reference into each of its cells, from the count pass's log
// (which it frees) or binned again; `offsets` go from the cells' ends to their starts.
BulkVector<std::uint32_t> fillReferences(const Primitives& prims, const Binner& binner,
                                         const std::vector<std::uint8_t>& role, ReferenceCount& counted,
                                         BulkVector<std::uint32_t>& offsets) {
  BulkVector<std::uint32_t> refs;
  refs.resize(counted.total);
  const bool replay = counted.replay;
  tbb::parallel_for(std::size_t(0), chunkCount(role.size()), [&](std::size_t j) {
    std::span<const std::span<const std::uint32_t>> stretches;
    if (replay) stretches = counted.log[j];
    CellLogReader log(stretches);
    for (auto [i, end] = chunkRange(j, role.size()); i != end; ++i) {
      if (role[i] == kOutlier || role[i] == kNoCell) continue;
      const std::uint32_t ref = prims.ref(i, role[i] == kMultiCell ? gridref::kMultiCellBit : 0);
      auto put = [&](std::size_t c) {
        refs[std::atomic_ref<std::uint32_t>(offsets[c]).fetch_sub(1, std::memory_order_relaxed) - 1] = ref;
      };
      if (replay) {
        std::uint32_t entry;
        do {
          entry = log.next();
          put(entry & ~kLastCell);
        } while (!(entry & kLastCell));
      } else
        prims.bin(binner, i, put);
    }
  });
  counted.log.clear();
  counted.arenas.reset();
  return refs;
}

// Each cell's references in key order, whatever order the threads filled them in. The fill pass
// walks a chunk's primitives in key order and writes each cell from its end, so a cell filled by
// one chunk, or by chunks taken in order, holds them in descending order: reversed, it is sorted,
// and std::sort (an insertion sort on short runs, quadratic on descending ones) runs only where
// threads interleaved.
void sortCellReferences(const BulkVector<std::uint32_t>& offsets, BulkVector<std::uint32_t>& refs) {
  const auto byKey = [](std::uint32_t x, std::uint32_t y) { return gridref::key(x) < gridref::key(y); };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, offsets.size() - 1, 4096),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t c = range.begin(); c != range.end(); ++c) {
                        const auto begin = refs.begin() + offsets[c], end = refs.begin() + offsets[c + 1];
                        std::reverse(begin, end);
                        if (!std::is_sorted(begin, end, byKey)) std::sort(begin, end, byKey);
                      }
                    });
}

// The octant distance fields (build_distances.h) over the cells that hold references; `most`
// gets the most references a cell holds, in the same parallel pass.
BulkVector<std::uint8_t> topDistances(GridResolution res, const BulkVector<std::uint32_t>& offsets, std::size_t& most) {
  const std::size_t cells = offsets.size() - 1;
  BulkVector<std::uint8_t> occupied(cells);
  most = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, cells, kCellGrain), std::size_t(0),
      [&](const tbb::blocked_range<std::size_t>& range, std::size_t m) {
        for (std::size_t c = range.begin(); c != range.end(); ++c) {
          const std::uint32_t n = offsets[c + 1] - offsets[c];
          occupied[c] = n > 0;
          m = std::max<std::size_t>(m, n);
        }
        return m;
      },
      [](std::size_t x, std::size_t y) { return std::max(x, y); });
  return octantDistances(res, occupied);
}

// The leaves: nested grids if asked for; a flat grid when they would not fit in the memory
// limit, and a refusal when even that, padded to pairs, does not.
LeafLevel buildLeaves(const TopBinning& binning, const GridSettings& settings) {
  const bool nest = settings.nestedLambda > 0, withBlocks = quadTestAvailable();
  std::optional<LeafLevel> leafLevel = buildLeafLevel(binning, settings, nest, withBlocks);
  if (!leafLevel && nest) leafLevel = buildLeafLevel(binning, settings, false, withBlocks);
  if (!leafLevel)
    refuse(binning.res, double(binning.offsets.size() - 1), double(binning.refs.size()), false,
           settings.memoryLimitBytes);
  return std::move(*leafLevel);
}

// What a build computes before it commits to the grid: both levels, and their figures.
struct GridLevels {
  BulkVector<std::uint8_t> distance;
  LeafLevel leaves;
  CellBoxFrame boxFrame{Vec3(0), Vec3(1)};
  std::size_t multiCell = 0, topRefs = 0, maxTopRefs = 0;
};

// A grid with nothing in it: one empty cell, every distance 1.
GridLevels emptyLevels() {
  GridLevels out;
  out.leaves.top.assign(1, GridTopCell{});
  out.distance.assign(8, 1);
  out.leaves.leafOffsets.assign(1, 0);
  return out;
}

// The top level binned (count, cell ends, fill, sort), its distance fields, then the leaves.
GridLevels binLevels(const Primitives& prims, const Box& bounds, GridResolution res, const CellSize& cell,
                     const GridSettings& settings, std::vector<std::uint8_t>& role) {
  const std::size_t cells = std::size_t(res.nx) * res.ny * res.nz;
  const Binner binner(bounds, res);
  BulkVector<std::uint32_t> offsets;
  offsets.assign(cells + 1, 0);
  ReferenceCount counted;
  countReferences(prims, binner, res, settings.memoryLimitBytes, role, offsets, counted);
  countsToCellEnds(offsets);
  BulkVector<std::uint32_t> refs = fillReferences(prims, binner, role, counted, offsets);
  sortCellReferences(offsets, refs);
  GridLevels out;
  out.distance = topDistances(res, offsets, out.maxTopRefs);
  out.multiCell = counted.multiCell;
  out.topRefs = refs.size();
  const TopBinning binning{prims.triangles, prims.spheres,      res,     bounds.lo, cell.size,
                           cell.inverse,    binner.magnitude(), offsets, refs};
  out.leaves = buildLeaves(binning, settings);
  out.boxFrame = cellBoxFrame(cell.size, binner.magnitude());
  return out;
}

}  // namespace

void Grid::build(std::span<const Triangle> triangles, std::span<const Sphere> spheres, const GridSettings& settings) {
  // The automatic resolution never refuses while λ can halve: the cells' own estimate below keeps
  // them to half the limit, and when the references still do not fit, half the cells again.
  const auto start = std::chrono::steady_clock::now();
  GridSettings attempt = settings;
  for (;;) {
    try {
      buildOnce(triangles, spheres, attempt);
      break;
    } catch (const MemoryRefusal&) {
      if (!settings.resolution.isAuto()) throw;
      // All primitives, outliers included: never above the λ the attempt used.
      attempt.lambda = (attempt.lambda > 0 ? attempt.lambda : autoLambda(triangles.size() + spheres.size())) / 2;
      if (attempt.lambda < 1e-3) throw;
    }
  }
  m_buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void Grid::buildOnce(std::span<const Triangle> triangles, std::span<const Sphere> spheres,
                     const GridSettings& settings) {
  const Primitives prims{triangles, spheres};
  checkReferenceable(prims);
  // Per primitive: kInGrid, kMultiCell or kNoCell (set by the count pass), or kOutlier.
  std::vector<std::uint8_t> role(prims.size(), kInGrid);
  Box primitives;
  std::vector<std::uint32_t> outliers = chooseOutliers(
      role.size(), [&](std::size_t i) { return prims.bounds(i); }, role, primitives);
  for (std::uint32_t& o : outliers) o = prims.ref(o, 0);
  const Box bounds = cushionedBounds(primitives);
  const GridResolution res = chooseResolution(bounds, role.size() - outliers.size(), settings);
  const CellSize cell = cellSizes(bounds, res);
  GridLevels levels = bounds.empty() ? emptyLevels() : binLevels(prims, bounds, res, cell, settings, role);

  // Commit only now, so that a refused build leaves the grid as it was.
  m_triangles = triangles;
  m_spheres = spheres;
  m_res = res;
  m_bounds = bounds;
  m_cellSize = cell.size;
  m_invCellSize = cell.inverse;
  m_boxFrameGrowth = levels.boxFrame.growth;
  m_boxStep = levels.boxFrame.step;
  m_distance = std::move(levels.distance);
  m_top = std::move(levels.leaves.top);
  m_leafOffsets = std::move(levels.leaves.leafOffsets);
  m_leafRefs = std::move(levels.leaves.leafRefs);
  m_quads = std::move(levels.leaves.blocks.quads);
  m_blockedLeaves = levels.leaves.blocks.blockedLeaves;
  m_minBlockedLeafTriangles = levels.leaves.blocks.minTriangles;
  m_nestedGrids = levels.leaves.nestedGrids;
  m_topRefs = levels.topRefs;
  m_maxTopRefs = levels.maxTopRefs;
  m_outliers = std::move(outliers);
  m_multiCellPrims = levels.multiCell;
}

}  // namespace raygrid
