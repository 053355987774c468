// The nested level: per top cell a resolution, then in parallel over the top cells their leaves
// (a crowded cell's references binned into its own grid), padded to pairs, and their boxes; the
// leaves are laid out after one prefix sum.
#include "raygrid/accel/grid_nested.h"

#include <algorithm>
#include <atomic>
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
// times the cell's own is coarsened, every axis halved, until it does not: uncapped, long facets
// multiply the level's references, memory and build time far beyond what the rays gain
// (docs/grid.md, "Build: levers tried"). `boxes` are the cell's
// references' bounding boxes, in order: the cells that get here are those the cap coarsens, often
// more than once, and the boxes, per-thread scratch, are taken once for all the halvings.
GridResolution capNestedGrowth(const TopBinning& in, std::size_t c, GridResolution sub, std::span<const Box> boxes) {
  while (std::size_t(sub.nx) * sub.ny * sub.nz > 1) {
    const std::uint8_t n[3] = {std::uint8_t(sub.nx), std::uint8_t(sub.ny), std::uint8_t(sub.nz)};
    const Binner nested = nestedBinner(in, c, n);
    // The sum only grows: once past the cap, the rest cannot bring it back.
    const std::size_t cap = kMaxNestedGrowth * refCount(in, c);
    std::size_t estimate = 0;
    for (std::size_t i = 0; i < boxes.size() && estimate <= cap; ++i) estimate += nested.boxCells(boxes[i]);
    if (estimate <= cap) break;
    sub = {(sub.nx + 1) / 2, (sub.ny + 1) / 2, (sub.nz + 1) / 2};
  }
  return sub;
}

// Where a thread keeps the leaves of the nested cells it bins until they are laid out: blocks of
// huge pages, filled one after the other. Per-cell vectors would cost a malloc each and a fault per
// fresh 4 KiB page (scene/bulk_allocator.h).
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

// A nested cell's leaves until they are laid out: per leaf its size, and the references; and
// whether any is a sphere's (if not, a leaf's size is its triangles', as the blocks count them).
struct NestedLeaves {
  std::span<const std::uint32_t> sizes, refs;
  bool spheres = false;
};

// Scratch reused across the cells a thread bins: (leaf in this grid, reference), then per leaf
// its references and its triangles.
struct BinScratch {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> binned;
  std::vector<std::uint32_t> start, triangles;
  std::vector<Box> boxes;  // for the growth cap
};

// One nested cell's leaves at resolution n, each in key order and padded to pairs
// (grid_leaf_pairs.h), one after the other, in room taken from `arena`, with the per-leaf sizes
// in room of their own; and the union of the references' boxes grown by `margin` (the cell's box,
// while its primitives are at hand). The references' bounding-box cells are summed on the way,
// so that the growth cap's estimate costs no pass of its own at the resolution most cells keep:
// past `cap` the cell gives up before taking any room (kOverCap). So does it, without knowing
// (kGaveUp), when the sum outruns the cap's pace (cap / references per reference, allowing 8
// references' worth from the start): binning a cell that the cap then coarsens is wasted, and
// the cap's own estimate costs far less than the binning (docs/grid.md, "Build: levers tried").
//
// Everything it calls is inlined (flatten): the binner's per-reference functions are the nested
// level's inner loop, and left to itself the compiler kept some of them calls as this file grew
// (docs/grid.md, "Build: levers tried").
enum class Binned { kDone, kOverCap, kGaveUp };
[[gnu::flatten]] Binned binNestedCell(const TopBinning& in, std::size_t c, const std::uint8_t n[3], std::size_t cap,
                                      const Vec3& margin, LeafArena& arena, BinScratch& scratch, NestedLeaves& leaves,
                                      Box& box) {
  const Binner sub = nestedBinner(in, c, n);
  auto& binned = scratch.binned;
  auto& start = scratch.start;
  auto& triangles = scratch.triangles;
  binned.clear();
  binned.reserve(2 * refCount(in, c));
  std::size_t firstSphere = std::size_t(-1), estimate = 0;
  const std::size_t total = refCount(in, c);
  for (std::uint32_t i = in.offsets[c]; i < in.offsets[c + 1]; ++i) {
    const std::uint32_t ref = in.refs[i], index = ref & gridref::kIndexMask;
    const std::size_t first = binned.size();
    auto emit = [&](std::size_t l) { binned.emplace_back(std::uint32_t(l), ref); };
    const Box b = primitiveBox(in, ref);
    box.extend(b.lo - margin);
    box.extend(b.hi + margin);
    // The sum only grows: once past the cap, the rest cannot bring it back. Checked before the
    // reference is binned, so that a cell given up has binned only references within the pace.
    const std::size_t seen = i + 1 - in.offsets[c];
    Binned verdict = Binned::kDone;
    auto admit = [&](std::size_t cells) {
      estimate += cells;
      if (estimate > cap)
        verdict = Binned::kOverCap;
      else if (estimate * total > cap * std::max<std::size_t>(seen, 8))
        verdict = Binned::kGaveUp;
      return verdict == Binned::kDone;
    };
    if (ref & gridref::kSphereBit) {
      firstSphere = std::min(firstSphere, first);
      sub.sphere(in.spheres[index], b, emit, admit);
    } else {
      sub.triangle(in.triangles[index], b, emit, admit);
    }
    if (verdict != Binned::kDone) return verdict;
    // Multi-cell now means in more than one leaf: several top cells, or several of these.
    if (binned.size() - first > 1)
      for (std::size_t k = first; k < binned.size(); ++k) binned[k].second |= gridref::kMultiCellBit;
  }
  firstSphere = std::min(firstSphere, binned.size());
  // A stable counting sort by leaf keeps each leaf in key order: the cell's references come in
  // key order, triangles before spheres, so each leaf's triangles come first too.
  const std::size_t count = std::size_t(n[0]) * n[1] * n[2];
  start.assign(count + 1, 0);
  triangles.assign(count, 0);
  for (std::size_t k = 0; k < firstSphere; ++k) ++triangles[binned[k].first];
  for (const auto& [l, ref] : binned) ++start[l + 1];
  const std::span<std::uint32_t> sizes = arena.take(count);
  for (std::size_t l = 0; l < count; ++l) {
    sizes[l] = start[l + 1] + (triangles[l] & 1);
    start[l + 1] = start[l] + sizes[l];
  }
  const std::span<std::uint32_t> out = arena.take(start[count]);
  for (std::size_t k = 0; k < firstSphere; ++k) out[start[binned[k].first]++] = binned[k].second;
  // An odd triangle run repeats its last triangle (its run is complete now), before the spheres.
  for (std::size_t l = 0; l < count; ++l)
    if (triangles[l] & 1) {
      out[start[l]] = out[start[l] - 1];
      ++start[l];
    }
  for (std::size_t k = firstSphere; k < binned.size(); ++k) out[start[binned[k].first]++] = binned[k].second;
  leaves = {sizes, out, firstSphere < binned.size()};
  return Binned::kDone;
}

}  // namespace

std::optional<LeafLevel> buildLeafLevel(const TopBinning& in, const GridSettings& settings, bool nest, bool blocks) {
  const std::size_t cells = cellCount(in);
  LeafLevel out;
  // Every record is written by the loop below, empty cells' too: no serial pass to initialise them.
  out.top.resize(cells);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 4096), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t c = range.begin(); c != range.end(); ++c) {
      out.top[c] = GridTopCell{};
      if (refCount(in, c) > 0) out.top[c].n[0] = out.top[c].n[1] = out.top[c].n[2] = 1;
    }
  });
  std::vector<std::uint32_t> crowded;
  if (nest)
    for (std::size_t c = 0; c < cells; ++c)
      if (refCount(in, c) > settings.nestThreshold) crowded.push_back(std::uint32_t(c));

  // The crowded cells are binned before the leaves are numbered: a cell's resolution is known
  // only once its growth cap has been checked, and the check sums what the binning computes
  // anyway. Their leaves wait in per-thread arenas; the binning gives up (and the level is
  // refused, as it would be once laid out) as soon as the references it has taken alone pass the
  // memory limit.
  const CellBoxFrame frame = cellBoxFrame(in.cellSize, in.magnitude);
  const Vec3 margin = cellBoxMargin(in.cellSize, in.magnitude);
  std::vector<NestedLeaves> nestedLeaves(crowded.size());
  tbb::enumerable_thread_specific<LeafArena> arenas;
  std::atomic<std::size_t> taken{0};
  std::atomic<bool> overLimit{false};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, crowded.size(), 4), [&](const tbb::blocked_range<std::size_t>& range) {
    thread_local BinScratch scratch;
    for (std::size_t k = range.begin(); k != range.end() && !overLimit.load(std::memory_order_relaxed); ++k) {
      const std::size_t c = crowded[k];
      GridResolution sub =
          autoResolution(Box{Vec3(0), in.cellSize}, refCount(in, c), settings.nestedLambda, kMaxNestedPerAxis);
      if (std::size_t(sub.nx) * sub.ny * sub.nz <= 1) continue;  // unsplit
      const std::uint8_t n[3] = {std::uint8_t(sub.nx), std::uint8_t(sub.ny), std::uint8_t(sub.nz)};
      Box box;
      const Binned binned =
          binNestedCell(in, c, n, kMaxNestedGrowth * refCount(in, c), margin, arenas.local(), scratch, nestedLeaves[k], box);
      if (binned != Binned::kDone) {
        // Past the growth cap at the first resolution, or likely to be (rare but for long
        // primitives): the cap's estimate alone, then the binning at what it leaves.
        if (binned == Binned::kOverCap) sub = {(sub.nx + 1) / 2, (sub.ny + 1) / 2, (sub.nz + 1) / 2};
        scratch.boxes.clear();
        for (std::uint32_t i = in.offsets[c]; i < in.offsets[c + 1]; ++i) scratch.boxes.push_back(primitiveBox(in, in.refs[i]));
        sub = capNestedGrowth(in, c, sub, scratch.boxes);
        if (std::size_t(sub.nx) * sub.ny * sub.nz <= 1) continue;
        const std::uint8_t m[3] = {std::uint8_t(sub.nx), std::uint8_t(sub.ny), std::uint8_t(sub.nz)};
        box = Box{};
        binNestedCell(in, c, m, std::size_t(-1), margin, arenas.local(), scratch, nestedLeaves[k], box);
      }
      GridTopCell& tc = out.top[c];
      tc.n[0] = std::uint8_t(sub.nx);
      tc.n[1] = std::uint8_t(sub.ny);
      tc.n[2] = std::uint8_t(sub.nz);
      quantizeCellBox(in, frame, c, box, tc);
      const std::size_t sofar = taken += nestedLeaves[k].refs.size();
      if (twoLevelMemoryBytes(cells, 0, sofar) > settings.memoryLimitBytes)
        overLimit.store(true, std::memory_order_relaxed);
    }
  });
  if (overLimit) return std::nullopt;

  std::size_t leaves = 0, nestedGrids = 0;
  for (std::size_t c = 0; c < cells; ++c) {
    const std::size_t n = std::size_t(out.top[c].n[0]) * out.top[c].n[1] * out.top[c].n[2];
    out.top[c].firstLeaf = std::uint32_t(leaves);
    leaves += n;
    nestedGrids += n > 1;
    if (leaves >= 0xffffffffu)
      throw std::runtime_error(fmt::format("grid resolution {}: more than 2^32 cells", in.res.str()));
  }
  if (twoLevelMemoryBytes(cells, leaves, in.refs.size()) > settings.memoryLimitBytes) return std::nullopt;
  out.nestedGrids = nestedGrids;

  // Per leaf its size first (every leaf belongs to one occupied cell, which writes it), then its
  // start offset; with blocks, the leaves' triangle counts (padded to pairs, as laid out) summed.
  BulkVector<std::uint32_t>& offsets = out.leafOffsets;
  offsets.resize(leaves + 1);
  tbb::enumerable_thread_specific<LeafTriangleCounts> nestedCounts, unsplitCounts;
  // A nested leaf's triangles: its size, in a cell without spheres (no need to read it again).
  auto nestedTriangles = [&](const NestedLeaves& nested, std::size_t j, std::size_t at) {
    if (!nested.spheres) return nested.sizes[j];
    std::uint32_t t = 0;
    while (t < nested.sizes[j] && !(nested.refs[at + t] & gridref::kSphereBit)) ++t;
    return t;
  };
  auto unsplitTriangles = [&](std::size_t c) {
    std::uint32_t t = 0;
    for (std::uint32_t i = in.offsets[c]; i < in.offsets[c + 1]; ++i) t += !(in.refs[i] & gridref::kSphereBit);
    return t + (t & 1);
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, crowded.size(), 64),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      LeafTriangleCounts* counts = blocks ? &nestedCounts.local() : nullptr;
                      for (std::size_t k = range.begin(); k != range.end(); ++k) {
                        const NestedLeaves& nested = nestedLeaves[k];
                        const std::size_t first = out.top[crowded[k]].firstLeaf;
                        std::copy(nested.sizes.begin(), nested.sizes.end(), offsets.begin() + first);
                        if (!counts) continue;
                        // Fewer than 4 references, fewer than 4 triangles: no blocks.
                        for (std::size_t j = 0, at = 0; j < nested.sizes.size(); at += nested.sizes[j], ++j)
                          if (nested.sizes[j] >= 4) counts->add(nestedTriangles(nested, j, at));
                      }
                    });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 1024), [&](const tbb::blocked_range<std::size_t>& range) {
    LeafTriangleCounts* counts = blocks ? &unsplitCounts.local() : nullptr;
    for (std::size_t c = range.begin(); c != range.end(); ++c) {
      GridTopCell& tc = out.top[c];
      if (!unsplit(tc)) continue;
      const std::uint32_t* begin = in.refs.data() + in.offsets[c];
      const std::uint32_t* end = in.refs.data() + in.offsets[c + 1];
      offsets[tc.firstLeaf] = pairedSize(begin, end);
      Box box;
      std::uint32_t t = 0;
      for (const std::uint32_t* r = begin; r != end; ++r) {
        const Box b = primitiveBox(in, *r);
        box.extend(b.lo - margin);
        box.extend(b.hi + margin);
        t += !(*r & gridref::kSphereBit);
      }
      if (counts) counts->add(t + (t & 1));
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
  const std::size_t used = twoLevelMemoryBytes(cells, leaves, total);
  if (used > settings.memoryLimitBytes) return std::nullopt;

  // The blocks are planned before the references are laid out, so that each reference is copied
  // once, to its place after any blocked leaf's two words: addLeafBlocks() after the level copies
  // every reference a second time, into fresh memory.
  if (blocks) {
    LeafTriangleCounts counts;
    nestedCounts.combine_each([&](const LeafTriangleCounts& part) { counts.merge(part); });
    unsplitCounts.combine_each([&](const LeafTriangleCounts& part) { counts.merge(part); });
    out.blocks = planLeafBlocks(counts, total, settings.memoryLimitBytes - used);
  }
  const bool blocked = !out.blocks.quads.empty();
  out.leafRefs.resize(total + 2 * out.blocks.blockedLeaves);  // every reference written below
  // The leaves the plan serves, found again where their triangles are counted (a leaf holds no
  // more triangles than references; a kind of leaf whose largest count is below the threshold
  // is not looked at), in order.
  std::vector<BlockedLeaf> blockedLeaves;
  if (blocked) {
    const std::uint32_t least = out.blocks.minTriangles;
    auto most = [](tbb::enumerable_thread_specific<LeafTriangleCounts>& parts) {
      std::uint32_t m = 0;
      parts.combine_each([&](const LeafTriangleCounts& part) { m = std::max(m, part.most); });
      return m;
    };
    const std::size_t crowdedToSearch = most(nestedCounts) >= least ? crowded.size() : 0;
    const std::size_t cellsToSearch = most(unsplitCounts) >= least ? cells : 0;
    tbb::enumerable_thread_specific<std::vector<BlockedLeaf>> found;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, crowdedToSearch, 64),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t k = range.begin(); k != range.end(); ++k) {
                          const NestedLeaves& nested = nestedLeaves[k];
                          const std::size_t first = out.top[crowded[k]].firstLeaf;
                          for (std::size_t j = 0, at = 0; j < nested.sizes.size(); at += nested.sizes[j], ++j) {
                            if (nested.sizes[j] < least) continue;
                            const std::uint32_t t = nestedTriangles(nested, j, at);
                            if (t >= least) found.local().push_back({std::uint32_t(first + j), t / 4});
                          }
                        }
                      });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cellsToSearch, 1024),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t c = range.begin(); c != range.end(); ++c) {
                          const std::uint32_t l = out.top[c].firstLeaf;
                          if (!unsplit(out.top[c]) || offsets[l + 1] - offsets[l] < least) continue;
                          const std::uint32_t t = unsplitTriangles(c);
                          if (t >= least) found.local().push_back({l, t / 4});
                        }
                      });
    blockedLeaves.reserve(out.blocks.blockedLeaves);
    found.combine_each([&](const std::vector<BlockedLeaf>& part) {
      blockedLeaves.insert(blockedLeaves.end(), part.begin(), part.end());
    });
    std::sort(blockedLeaves.begin(), blockedLeaves.end(),
              [](const BlockedLeaf& x, const BlockedLeaf& y) { return x.leaf < y.leaf; });
    shiftLeafOffsets(blockedLeaves, offsets);
  }
  // Where leaf l's references go: after its two words if it has blocks.
  auto place = [&](std::size_t l) {
    return out.leafRefs.data() + (offsets[l] & gridleaf::kOffsetMask) + (offsets[l] & gridleaf::kBlocked ? 2 : 0);
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 4096), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t c = range.begin(); c != range.end(); ++c)
      if (unsplit(out.top[c]))
        copyPairedLeaf(in.refs.data() + in.offsets[c], in.refs.data() + in.offsets[c + 1], place(out.top[c].firstLeaf));
  });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, crowded.size(), 64),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t k = range.begin(); k != range.end(); ++k) {
                        const auto [sizes, refs, spheres] = nestedLeaves[k];
                        const std::size_t first = out.top[crowded[k]].firstLeaf, n = sizes.size();
                        if (n == 0) continue;  // unsplit after all
                        // In one piece unless a leaf of the cell has words of its own.
                        const std::size_t from = offsets[first] & gridleaf::kOffsetMask;
                        if ((offsets[first + n] & gridleaf::kOffsetMask) - from == refs.size()) {
                          std::copy(refs.begin(), refs.end(), out.leafRefs.begin() + from);
                          continue;
                        }
                        for (std::size_t j = 0, at = 0; j < n; at += sizes[j], ++j)
                          std::copy(refs.begin() + at, refs.begin() + at + sizes[j], place(first + j));
                      }
                    });
  if (blocked) {
    writeLeafBlockWords(blockedLeaves, offsets, out.leafRefs);
    fillLeafBlocks(in.triangles, offsets, out.leafRefs, out.blocks);
  }
  return out;
}

}  // namespace raygrid
