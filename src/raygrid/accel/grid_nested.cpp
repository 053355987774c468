// The nested level: per top cell a resolution, then in parallel over the top cells their leaves
// (a crowded cell's references binned into its own grid), padded to pairs, and their boxes; the
// leaves are laid out after one prefix sum.
#include "raygrid/accel/grid_nested.h"

#include <algorithm>
#include <span>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "raygrid/accel/grid_binner.h"
#include "raygrid/accel/grid_cell_bounds.h"
#include "raygrid/accel/grid_leaf_pairs.h"

namespace raygrid {

namespace {

constexpr std::size_t kMaxNestedGrowth = 16;

std::size_t cellCount(const TopBinning& in) { return in.offsets.size() - 1; }
std::size_t refCount(const TopBinning& in, std::size_t c) { return in.offsets[c + 1] - in.offsets[c]; }
bool unsplit(const GridTopCell& tc) { return tc.n[0] == 1 && tc.n[1] == 1 && tc.n[2] == 1; }

// A top cell's corner exactly as the walk computes it.
Vec3 cellCorner(const TopBinning& in, std::size_t c) {
  const std::size_t nx = std::size_t(in.res.nx), ny = std::size_t(in.res.ny);
  const std::size_t cx = c % nx, cy = c / nx % ny, cz = c / (nx * ny);
  return {in.lo.x + double(cx) * in.cellSize.x, in.lo.y + double(cy) * in.cellSize.y,
          in.lo.z + double(cz) * in.cellSize.z};
}

Binner nestedBinner(const TopBinning& in, std::size_t c, const std::uint8_t n[3]) {
  return Binner(cellCorner(in, c), in.cellSize, in.invCellSize, n, in.magnitude);
}

Box primitiveBox(const TopBinning& in, std::uint32_t ref) {
  const std::uint32_t index = ref & gridref::kIndexMask;
  return ref & gridref::kSphereBit ? in.spheres[index].bounds() : in.triangles[index].bounds();
}

// Long primitives (the thin facets of a tessellated cylinder) lie in many nested cells each. A
// nested grid whose references, counted by their bounding boxes, would pass kMaxNestedGrowth
// times the cell's own is coarsened, every axis halved, until it does not: on rings_size7 the
// uncapped grids took 7 references per top-level one, 150 MiB and a 5.5 s build; capped at 16,
// 2.2 references, 45 MiB and 1.3 s, for 15 % slower rays (docs/grid.md).
GridResolution capNestedGrowth(const TopBinning& in, std::size_t c, GridResolution sub) {
  // The boxes are taken anew at each halving rather than kept: most cells pass at the first try,
  // and a copy of every box cost more than taking it again.
  while (std::size_t(sub.nx) * sub.ny * sub.nz > 1) {
    const std::uint8_t n[3] = {std::uint8_t(sub.nx), std::uint8_t(sub.ny), std::uint8_t(sub.nz)};
    const Binner nested = nestedBinner(in, c, n);
    // The sum only grows: once past the cap, the rest cannot bring it back.
    const std::size_t cap = kMaxNestedGrowth * refCount(in, c);
    std::size_t estimate = 0;
    for (std::uint32_t i = in.offsets[c]; i < in.offsets[c + 1] && estimate <= cap; ++i)
      estimate += nested.boxCells(primitiveBox(in, in.refs[i]));
    if (estimate <= cap) break;
    sub = {(sub.nx + 1) / 2, (sub.ny + 1) / 2, (sub.nz + 1) / 2};
  }
  return sub;
}

// Where a thread keeps the leaves of the nested cells it bins until they are laid out: blocks of
// huge pages, filled one after the other. Per-cell vectors had cost a malloc each and a fault per
// fresh 4 KiB page (some 10 µs on the VM measured; rings_size7's cells hold 39 MB).
class LeafArena {
 public:
  std::span<std::uint32_t> take(std::size_t n) {
    if (m_blocks.empty() || m_used + n > m_blocks.back().size()) {
      m_blocks.emplace_back(std::max(n, kBlock));  // left unwritten: the caller fills it
      m_used = 0;
    }
    m_used += n;
    return {m_blocks.back().data() + (m_used - n), n};
  }

 private:
  static constexpr std::size_t kBlock = std::size_t(1) << 20;  // references: 4 MiB
  std::vector<BulkVector<std::uint32_t>> m_blocks;
  std::size_t m_used = 0;
};

// One nested cell's leaves, each in key order and padded to pairs (grid_leaf_pairs.h), one after
// the other, in room taken from `arena`; writes the per-leaf sizes into sizes[0, leaves) and the
// union of the references' boxes grown by `margin` into box (the cell's box, while its
// primitives are at hand).
std::span<const std::uint32_t> binNestedCell(const TopBinning& in, std::size_t c, const GridTopCell& tc,
                                             const Vec3& margin, LeafArena& arena, std::uint32_t* sizes, Box& box) {
  const Binner sub = nestedBinner(in, c, tc.n);
  // Scratch reused across the cells a thread bins: (leaf in this grid, reference), then per leaf
  // its references and its triangles.
  thread_local std::vector<std::pair<std::uint32_t, std::uint32_t>> binned;
  thread_local std::vector<std::uint32_t> start, triangles;
  binned.clear();
  binned.reserve(2 * refCount(in, c));
  std::size_t firstSphere = std::size_t(-1);
  for (std::uint32_t i = in.offsets[c]; i < in.offsets[c + 1]; ++i) {
    const std::uint32_t ref = in.refs[i], index = ref & gridref::kIndexMask;
    const std::size_t first = binned.size();
    auto emit = [&](std::size_t l) { binned.emplace_back(std::uint32_t(l), ref); };
    const Box b = primitiveBox(in, ref);
    box.extend(b.lo - margin);
    box.extend(b.hi + margin);
    if (ref & gridref::kSphereBit) {
      firstSphere = std::min(firstSphere, first);
      sub.sphere(in.spheres[index], emit);
    } else {
      sub.triangle(in.triangles[index], emit);
    }
    // Multi-cell now means in more than one leaf: several top cells, or several of these.
    if (binned.size() - first > 1)
      for (std::size_t k = first; k < binned.size(); ++k) binned[k].second |= gridref::kMultiCellBit;
  }
  firstSphere = std::min(firstSphere, binned.size());
  // A stable counting sort by leaf keeps each leaf in key order: the cell's references come in
  // key order, triangles before spheres, so each leaf's triangles come first too.
  const std::size_t n = std::size_t(tc.n[0]) * tc.n[1] * tc.n[2];
  start.assign(n + 1, 0);
  triangles.assign(n, 0);
  for (std::size_t k = 0; k < firstSphere; ++k) ++triangles[binned[k].first];
  for (const auto& [l, ref] : binned) ++start[l + 1];
  for (std::size_t l = 0; l < n; ++l) {
    sizes[l] = start[l + 1] + (triangles[l] & 1);
    start[l + 1] = start[l] + sizes[l];
  }
  const std::span<std::uint32_t> out = arena.take(start[n]);
  for (std::size_t k = 0; k < firstSphere; ++k) out[start[binned[k].first]++] = binned[k].second;
  // An odd triangle run repeats its last triangle (its run is complete now), before the spheres.
  for (std::size_t l = 0; l < n; ++l)
    if (triangles[l] & 1) {
      out[start[l]] = out[start[l] - 1];
      ++start[l];
    }
  for (std::size_t k = firstSphere; k < binned.size(); ++k) out[start[binned[k].first]++] = binned[k].second;
  return out;
}

}  // namespace

std::optional<LeafLevel> buildLeafLevel(const TopBinning& in, const GridSettings& settings, bool nest) {
  const std::size_t cells = cellCount(in);
  LeafLevel out;
  // Every record is written by the loop below, empty cells' too: no serial pass to initialise them.
  out.top.resize(cells);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 4096), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t c = range.begin(); c != range.end(); ++c) {
      out.top[c] = GridTopCell{};
      const std::size_t n = refCount(in, c);
      if (n == 0) continue;
      GridResolution sub{1, 1, 1};
      if (nest && n > settings.nestThreshold)
        sub = capNestedGrowth(in, c,
                              autoResolution(Box{Vec3(0), in.cellSize}, n, settings.nestedLambda, kMaxNestedPerAxis));
      out.top[c].n[0] = std::uint8_t(sub.nx);
      out.top[c].n[1] = std::uint8_t(sub.ny);
      out.top[c].n[2] = std::uint8_t(sub.nz);
    }
  });
  std::size_t leaves = 0;
  std::vector<std::uint32_t> nestedCells;
  for (std::size_t c = 0; c < cells; ++c) {
    const std::size_t n = std::size_t(out.top[c].n[0]) * out.top[c].n[1] * out.top[c].n[2];
    out.top[c].firstLeaf = std::uint32_t(leaves);
    leaves += n;
    if (n > 1) nestedCells.push_back(std::uint32_t(c));
    if (leaves >= 0xffffffffu)
      throw std::runtime_error(fmt::format("grid resolution {}: more than 2^32 cells", in.res.str()));
  }
  if (twoLevelMemoryBytes(cells, leaves, in.refs.size()) > settings.memoryLimitBytes) return std::nullopt;
  out.nestedGrids = nestedCells.size();

  // Per leaf its size first (every leaf belongs to one occupied cell, which writes it), then its
  // start offset.
  BulkVector<std::uint32_t>& offsets = out.leafOffsets;
  offsets.resize(leaves + 1);
  const CellBoxFrame frame = cellBoxFrame(in.cellSize, in.magnitude);
  const Vec3 margin = cellBoxMargin(in.cellSize, in.magnitude);
  std::vector<std::span<const std::uint32_t>> nestedRefs(nestedCells.size());
  tbb::enumerable_thread_specific<LeafArena> arenas;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nestedCells.size(), 4),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t k = range.begin(); k != range.end(); ++k) {
                        const std::size_t c = nestedCells[k];
                        GridTopCell& tc = out.top[c];
                        Box box;
                        nestedRefs[k] = binNestedCell(in, c, tc, margin, arenas.local(), &offsets[tc.firstLeaf], box);
                        quantizeCellBox(in, frame, c, box, tc);
                      }
                    });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t c = range.begin(); c != range.end(); ++c) {
      GridTopCell& tc = out.top[c];
      if (!unsplit(tc)) continue;
      const std::uint32_t* begin = in.refs.data() + in.offsets[c];
      const std::uint32_t* end = in.refs.data() + in.offsets[c + 1];
      offsets[tc.firstLeaf] = pairedSize(begin, end);
      Box box;
      for (const std::uint32_t* r = begin; r != end; ++r) {
        const Box b = primitiveBox(in, *r);
        box.extend(b.lo - margin);
        box.extend(b.hi + margin);
      }
      quantizeCellBox(in, frame, c, box, tc);
    }
  });
  std::size_t total = 0;
  for (std::size_t l = 0; l < leaves; ++l) {
    const std::size_t n = offsets[l];
    offsets[l] = std::uint32_t(total);
    total += n;
    if (total > 0xffffffffu)
      throw std::runtime_error(fmt::format("grid resolution {}: more than 2^32 references", in.res.str()));
  }
  offsets[leaves] = std::uint32_t(total);
  if (twoLevelMemoryBytes(cells, leaves, total) > settings.memoryLimitBytes) return std::nullopt;

  out.leafRefs.resize(total);  // every reference written below
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 4096), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t c = range.begin(); c != range.end(); ++c)
      if (unsplit(out.top[c]))
        copyPairedLeaf(in.refs.data() + in.offsets[c], in.refs.data() + in.offsets[c + 1],
                       out.leafRefs.data() + offsets[out.top[c].firstLeaf]);
  });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nestedCells.size(), 64),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t k = range.begin(); k != range.end(); ++k)
                        std::copy(nestedRefs[k].begin(), nestedRefs[k].end(),
                                  out.leafRefs.begin() + offsets[out.top[nestedCells[k]].firstLeaf]);
                    });
  return out;
}

}  // namespace raygrid
