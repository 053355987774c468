// The nested level: per top cell a resolution, then in parallel over the top cells their leaves
// (a crowded cell's references binned into its own grid), padded to pairs, and their boxes; the
// leaves are laid out after one prefix sum.
#include "raygrid/accel/grid/build_nested.h"

#include <algorithm>
#include <atomic>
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
#include "raygrid/accel/grid/leaf_pairs.h"

namespace raygrid {

namespace {

constexpr std::size_t kMaxNestedGrowth = 16;
constexpr std::size_t kCellGrain = 1 << 16;  // top cells or leaves per task of the passes over them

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
  return ref & gridref::kSphereBit ? sphereBox(in.spheres[index]) : triangleBox(in.triangles[index]);
}

// A reference's bounding box and its largest coordinate magnitude (what the binner's margin
// takes), taken once for every resolution the growth cap tries. A top cell's references all have
// finite boxes: the top level bins no other.
struct ReferenceBox {
  Box box;
  double magnitude = 0;
};

ReferenceBox referenceBox(const TopBinning& in, std::uint32_t ref) {
  const Box box = primitiveBox(in, ref);
  return {box, std::max(maxAbs(box.lo), maxAbs(box.hi))};
}

// Long primitives (the thin facets of a tessellated cylinder) lie in many nested cells each. A
// nested grid whose references, counted by their bounding boxes, would pass kMaxNestedGrowth
// times the cell's own is coarsened, every axis halved, until it does not: uncapped, long facets
// multiply the level's references, memory and build time far beyond what the rays gain
// (docs/grid.md, "Build: levers tried"). `boxes` are the cell's
// references' bounding boxes, in order: the cells that get here are those the cap coarsens, often
// more than once, and the boxes, per-thread scratch, are taken once for all the halvings.
GridResolution capNestedGrowth(const TopBinning& in, std::size_t c, GridResolution sub,
                               std::span<const ReferenceBox> boxes) {
  while (std::size_t(sub.nx) * sub.ny * sub.nz > 1) {
    const std::uint8_t n[3] = {std::uint8_t(sub.nx), std::uint8_t(sub.ny), std::uint8_t(sub.nz)};
    const Binner nested = nestedBinner(in, c, n);
    // The sum only grows: once past the cap, the rest cannot bring it back.
    const std::size_t cap = kMaxNestedGrowth * refCount(in, c);
    std::size_t estimate = 0;
    for (std::size_t i = 0; i < boxes.size() && estimate <= cap; ++i)
      estimate += nested.boxCells(boxes[i].box, boxes[i].magnitude);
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
  std::vector<ReferenceBox> boxes;  // for the growth cap
  // Whether the last cell this thread nested was coarsened by the growth cap: neighbouring cells
  // hold alike primitives, so the next one likely is too, and takes the cap's estimate first.
  bool lastCapped = false;
};

// One nested cell's leaves at resolution n, each in key order and padded to pairs
// (leaf_pairs.h), one after the other, in room taken from `arena`, with the per-leaf sizes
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
    box.extend(b);  // grown by the margin once at the end: rounding is monotonic, so alike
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
  box = Box{box.lo - margin, box.hi + margin};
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

// A nested leaf's triangles, leaf j of `nested` starting at `at`: its size, in a cell without
// spheres (no need to read it again).
std::uint32_t nestedTriangles(const NestedLeaves& nested, std::size_t j, std::size_t at) {
  if (!nested.spheres) return nested.sizes[j];
  std::uint32_t t = 0;
  while (t < nested.sizes[j] && !(nested.refs[at + t] & gridref::kSphereBit)) ++t;
  return t;
}

// An unsplit cell's leaf's triangles, padded to pairs as laid out.
std::uint32_t unsplitTriangles(const TopBinning& in, std::size_t c) {
  std::uint32_t t = 0;
  for (std::uint32_t i = in.offsets[c]; i < in.offsets[c + 1]; ++i) t += !(in.refs[i] & gridref::kSphereBit);
  return t + (t & 1);
}

// buildLeafLevel() in its steps, over what they share: the top cells' records, the crowded cells
// and their leaves until they are laid out, and with blocks the leaves' triangle counts.
class LeafLevelBuilder {
 public:
  LeafLevelBuilder(const TopBinning& in, const GridSettings& settings, bool nest, bool blocks)
      : m_in(in),
        m_settings(settings),
        m_nest(nest),
        m_blocks(blocks),
        m_cells(cellCount(in)),
        m_frame(cellBoxFrame(in.cellSize, in.magnitude)),
        m_margin(cellBoxMargin(in.cellSize, in.magnitude)) {}

  std::optional<LeafLevel> build() {
    const std::size_t limit = m_settings.memoryLimitBytes;
    initialiseTopCells();
    findCrowdedCells();
    if (!nestCrowdedCells()) return std::nullopt;
    const std::size_t leaves = numberLeaves();
    if (twoLevelMemoryBytes(m_cells, leaves, m_in.refs.size()) > limit) return std::nullopt;
    sizeNestedLeaves(leaves);
    sizeUnsplitLeaves();
    const std::size_t total = leafStarts(leaves);
    const std::size_t used = twoLevelMemoryBytes(m_cells, leaves, total);
    if (used > limit) return std::nullopt;
    // The blocks are planned before the references are laid out, so that each reference is
    // copied once, to its place after any blocked leaf's two words: addLeafBlocks() after the
    // level would copy every reference a second time, into fresh memory.
    if (m_blocks) planBlocks(total, limit - used);
    const bool blocked = !m_out.blocks.quads.empty();
    m_out.leafRefs.resize(total + 2 * m_out.blocks.blockedLeaves);  // every reference written below
    std::vector<BlockedLeaf> blockedLeaves;
    if (blocked) {
      blockedLeaves = findBlockedLeaves();
      shiftLeafOffsets(blockedLeaves, m_out.leafOffsets);
    }
    copyUnsplitLeaves();
    copyNestedLeaves();
    if (blocked) {
      writeLeafBlockWords(blockedLeaves, m_out.leafOffsets, m_out.leafRefs);
      fillLeafBlocks(m_in.triangles, m_out.leafOffsets, m_out.leafRefs, m_out.blocks);
    }
    return std::move(m_out);
  }

 private:
  // Every record is written here, empty cells' too: no serial pass to initialise them. An
  // occupied cell is one leaf until it is nested.
  void initialiseTopCells() {
    m_out.top.resize(m_cells);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m_cells, 4096),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t c = range.begin(); c != range.end(); ++c) {
                          m_out.top[c] = GridTopCell{};
                          if (refCount(m_in, c) > 0) m_out.top[c].n[0] = m_out.top[c].n[1] = m_out.top[c].n[2] = 1;
                        }
                      });
  }

  // In cell order: the reduction joins each range's list to the one before it.
  void findCrowdedCells() {
    if (!m_nest) return;
    const std::size_t threshold = m_settings.nestThreshold;
    m_crowded = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, m_cells, kCellGrain), std::vector<std::uint32_t>(),
        [&](const tbb::blocked_range<std::size_t>& range, std::vector<std::uint32_t> found) {
          for (std::size_t c = range.begin(); c != range.end(); ++c)
            if (refCount(m_in, c) > threshold) found.push_back(std::uint32_t(c));
          return found;
        },
        [](std::vector<std::uint32_t> x, const std::vector<std::uint32_t>& y) {
          x.insert(x.end(), y.begin(), y.end());
          return x;
        });
  }

  // The crowded cells are binned before the leaves are numbered: a cell's resolution is known
  // only once its growth cap has been checked, and the check sums what the binning computes
  // anyway. Their leaves wait in per-thread arenas; the binning gives up (and the level is
  // refused, as it would be once laid out: false) as soon as the references it has taken alone
  // pass the memory limit.
  bool nestCrowdedCells() {
    m_nestedLeaves.resize(m_crowded.size());
    std::atomic<std::size_t> taken{0};
    std::atomic<bool> overLimit{false};
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, m_crowded.size(), 4), [&](const tbb::blocked_range<std::size_t>& range) {
          thread_local BinScratch scratch;
          for (std::size_t k = range.begin(); k != range.end() && !overLimit.load(std::memory_order_relaxed); ++k) {
            if (!nestCell(k, scratch)) continue;
            const std::size_t sofar = taken += m_nestedLeaves[k].refs.size();
            if (twoLevelMemoryBytes(m_cells, 0, sofar) > m_settings.memoryLimitBytes)
              overLimit.store(true, std::memory_order_relaxed);
          }
        });
    return !overLimit;
  }

  // Crowded cell k's nested grid: its resolution, its leaves and its box; false when it stays
  // unsplit after all.
  bool nestCell(std::size_t k, BinScratch& scratch) {
    const std::size_t c = m_crowded[k];
    GridResolution sub =
        autoResolution(Box{Vec3(0), m_in.cellSize}, refCount(m_in, c), m_settings.nestedLambda, kMaxNestedPerAxis);
    if (std::size_t(sub.nx) * sub.ny * sub.nz <= 1) return false;
    const GridResolution first = sub;
    Box box;
    // After a cell the cap coarsened, the cap's estimate first: binning at the first resolution
    // would likely be given up. Either way the resolution is capNestedGrowth()'s.
    const Binned binned = scratch.lastCapped
                              ? Binned::kGaveUp
                              : binAt(sub, c, kMaxNestedGrowth * refCount(m_in, c), scratch, m_nestedLeaves[k], box);
    if (binned != Binned::kDone) {
      // Past the growth cap at the first resolution, or likely to be (rare but for long
      // primitives): the cap's estimate alone, then the binning at what it leaves.
      if (binned == Binned::kOverCap) sub = {(sub.nx + 1) / 2, (sub.ny + 1) / 2, (sub.nz + 1) / 2};
      scratch.boxes.clear();
      for (std::uint32_t i = m_in.offsets[c]; i < m_in.offsets[c + 1]; ++i)
        scratch.boxes.push_back(referenceBox(m_in, m_in.refs[i]));
      sub = capNestedGrowth(m_in, c, sub, scratch.boxes);
      scratch.lastCapped = sub.nx != first.nx || sub.ny != first.ny || sub.nz != first.nz;
      if (std::size_t(sub.nx) * sub.ny * sub.nz <= 1) return false;
      box = Box{};
      binAt(sub, c, std::size_t(-1), scratch, m_nestedLeaves[k], box);
    }
    GridTopCell& tc = m_out.top[c];
    tc.n[0] = std::uint8_t(sub.nx);
    tc.n[1] = std::uint8_t(sub.ny);
    tc.n[2] = std::uint8_t(sub.nz);
    quantizeCellBox(m_in, m_frame, c, box, tc);
    return true;
  }

  // binNestedCell() at resolution sub, into this thread's arena.
  Binned binAt(GridResolution sub, std::size_t c, std::size_t cap, BinScratch& scratch, NestedLeaves& leaves,
               Box& box) {
    const std::uint8_t n[3] = {std::uint8_t(sub.nx), std::uint8_t(sub.ny), std::uint8_t(sub.nz)};
    return binNestedCell(m_in, c, n, cap, m_margin, m_arenas.local(), scratch, leaves, box);
  }

  // Each top cell's first leaf: the leaves, numbered cell after cell (a parallel prefix sum).
  // Throws past 2^32.
  std::size_t numberLeaves() {
    BulkVector<GridTopCell>& top = m_out.top;
    const std::size_t leaves = tbb::parallel_scan(
        tbb::blocked_range<std::size_t>(0, m_cells, kCellGrain), std::size_t(0),
        [&](const tbb::blocked_range<std::size_t>& range, std::size_t running, bool final) {
          for (std::size_t c = range.begin(); c != range.end(); ++c) {
            if (final) top[c].firstLeaf = std::uint32_t(running);
            running += std::size_t(top[c].n[0]) * top[c].n[1] * top[c].n[2];
          }
          return running;
        },
        [](std::size_t x, std::size_t y) { return x + y; });
    if (leaves >= 0xffffffffu)
      throw std::runtime_error(fmt::format("grid resolution {}: more than 2^32 cells", m_in.res.str()));
    // Only crowded cells are split.
    m_out.nestedGrids = std::size_t(std::count_if(m_crowded.begin(), m_crowded.end(), [&](std::uint32_t c) {
      return std::size_t(top[c].n[0]) * top[c].n[1] * top[c].n[2] > 1;
    }));
    return leaves;
  }

  // Per leaf its size first, in the offsets (every leaf belongs to one occupied cell, which
  // writes it); with blocks, the leaves' triangle counts (padded to pairs, as laid out) summed.
  void sizeNestedLeaves(std::size_t leaves) {
    m_out.leafOffsets.resize(leaves + 1);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m_crowded.size(), 64),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        LeafTriangleCounts* counts = m_blocks ? &m_nestedCounts.local() : nullptr;
                        for (std::size_t k = range.begin(); k != range.end(); ++k) {
                          const NestedLeaves& nested = m_nestedLeaves[k];
                          const std::size_t first = m_out.top[m_crowded[k]].firstLeaf;
                          std::copy(nested.sizes.begin(), nested.sizes.end(), m_out.leafOffsets.begin() + first);
                          if (!counts) continue;
                          // Fewer than 4 references, fewer than 4 triangles: no blocks.
                          for (std::size_t j = 0, at = 0; j < nested.sizes.size(); at += nested.sizes[j], ++j)
                            if (nested.sizes[j] >= 4) counts->add(nestedTriangles(nested, j, at));
                        }
                      });
  }

  // The unsplit cells' leaf sizes, as sizeNestedLeaves() writes the nested ones, and their boxes.
  void sizeUnsplitLeaves() {
    BulkVector<std::uint32_t>& offsets = m_out.leafOffsets;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m_cells, 1024),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        LeafTriangleCounts* counts = m_blocks ? &m_unsplitCounts.local() : nullptr;
                        for (std::size_t c = range.begin(); c != range.end(); ++c) {
                          GridTopCell& tc = m_out.top[c];
                          if (!unsplit(tc)) continue;
                          const std::uint32_t* begin = m_in.refs.data() + m_in.offsets[c];
                          const std::uint32_t* end = m_in.refs.data() + m_in.offsets[c + 1];
                          offsets[tc.firstLeaf] = pairedSize(begin, end);
                          BoxUnion boxes;
                          std::uint32_t t = 0;
                          for (const std::uint32_t* r = begin; r != end; ++r) {
                            boxes.extend(primitiveBox(m_in, *r));
                            t += !(*r & gridref::kSphereBit);
                          }
                          const Box all = boxes.box();
                          const Box box{all.lo - m_margin, all.hi + m_margin};  // as binNestedCell grows it
                          if (counts) counts->add(t + (t & 1));
                          quantizeCellBox(m_in, m_frame, c, box, tc);
                        }
                      });
  }

  // The leaves' sizes become their start offsets (a parallel prefix sum); returns the references
  // in all. Throws past 2^32 (the offsets written are then of no use).
  std::size_t leafStarts(std::size_t leaves) {
    BulkVector<std::uint32_t>& offsets = m_out.leafOffsets;
    const std::size_t total = tbb::parallel_scan(
        tbb::blocked_range<std::size_t>(0, leaves, kCellGrain), std::size_t(0),
        [&](const tbb::blocked_range<std::size_t>& range, std::size_t running, bool final) {
          for (std::size_t l = range.begin(); l != range.end(); ++l) {
            const std::size_t n = offsets[l];
            if (final) offsets[l] = std::uint32_t(running);
            running += n;
          }
          return running;
        },
        [](std::size_t x, std::size_t y) { return x + y; });
    if (total > 0xffffffffu)
      throw std::runtime_error(fmt::format("grid resolution {}: more than 2^32 references", m_in.res.str()));
    offsets[leaves] = std::uint32_t(total);
    return total;
  }

  void planBlocks(std::size_t refs, std::size_t byteLimit) {
    LeafTriangleCounts counts;
    m_nestedCounts.combine_each([&](const LeafTriangleCounts& part) { counts.merge(part); });
    m_unsplitCounts.combine_each([&](const LeafTriangleCounts& part) { counts.merge(part); });
    m_out.blocks = planLeafBlocks(counts, refs, byteLimit);
  }

  // The leaves the plan serves, found again where their triangles are counted (a leaf holds no
  // more triangles than references; a kind of leaf whose largest count is below the threshold
  // is not looked at), in order.
  std::vector<BlockedLeaf> findBlockedLeaves() {
    const BulkVector<std::uint32_t>& offsets = m_out.leafOffsets;
    const std::uint32_t least = m_out.blocks.minTriangles;
    auto most = [](tbb::enumerable_thread_specific<LeafTriangleCounts>& parts) {
      std::uint32_t m = 0;
      parts.combine_each([&](const LeafTriangleCounts& part) { m = std::max(m, part.most); });
      return m;
    };
    const std::size_t crowdedToSearch = most(m_nestedCounts) >= least ? m_crowded.size() : 0;
    const std::size_t cellsToSearch = most(m_unsplitCounts) >= least ? m_cells : 0;
    tbb::enumerable_thread_specific<std::vector<BlockedLeaf>> found;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, crowdedToSearch, 64),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t k = range.begin(); k != range.end(); ++k) {
                          const NestedLeaves& nested = m_nestedLeaves[k];
                          const std::size_t first = m_out.top[m_crowded[k]].firstLeaf;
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
                          const std::uint32_t l = m_out.top[c].firstLeaf;
                          if (!unsplit(m_out.top[c]) || offsets[l + 1] - offsets[l] < least) continue;
                          const std::uint32_t t = unsplitTriangles(m_in, c);
                          if (t >= least) found.local().push_back({l, t / 4});
                        }
                      });
    std::vector<BlockedLeaf> blockedLeaves;
    blockedLeaves.reserve(m_out.blocks.blockedLeaves);
    found.combine_each([&](const std::vector<BlockedLeaf>& part) {
      blockedLeaves.insert(blockedLeaves.end(), part.begin(), part.end());
    });
    std::sort(blockedLeaves.begin(), blockedLeaves.end(),
              [](const BlockedLeaf& x, const BlockedLeaf& y) { return x.leaf < y.leaf; });
    return blockedLeaves;
  }

  // Where leaf l's references go: after its two words if it has blocks.
  std::uint32_t* place(std::size_t l) {
    const BulkVector<std::uint32_t>& offsets = m_out.leafOffsets;
    return m_out.leafRefs.data() + (offsets[l] & gridleaf::kOffsetMask) + (offsets[l] & gridleaf::kBlocked ? 2 : 0);
  }

  void copyUnsplitLeaves() {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m_cells, 4096),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t c = range.begin(); c != range.end(); ++c)
                          if (unsplit(m_out.top[c]))
                            copyPairedLeaf(m_in.refs.data() + m_in.offsets[c], m_in.refs.data() + m_in.offsets[c + 1],
                                           place(m_out.top[c].firstLeaf));
                      });
  }

  void copyNestedLeaves() {
    const BulkVector<std::uint32_t>& offsets = m_out.leafOffsets;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m_crowded.size(), 64),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t k = range.begin(); k != range.end(); ++k) {
                          const auto [sizes, refs, spheres] = m_nestedLeaves[k];
                          const std::size_t first = m_out.top[m_crowded[k]].firstLeaf, n = sizes.size();
                          if (n == 0) continue;  // unsplit after all
                          // In one piece unless a leaf of the cell has words of its own.
                          const std::size_t from = offsets[first] & gridleaf::kOffsetMask;
                          if ((offsets[first + n] & gridleaf::kOffsetMask) - from == refs.size()) {
                            std::copy(refs.begin(), refs.end(), m_out.leafRefs.begin() + from);
                            continue;
                          }
                          for (std::size_t j = 0, at = 0; j < n; at += sizes[j], ++j)
                            std::copy(refs.begin() + at, refs.begin() + at + sizes[j], place(first + j));
                        }
                      });
  }

  const TopBinning& m_in;
  const GridSettings& m_settings;
  const bool m_nest, m_blocks;
  const std::size_t m_cells;
  const CellBoxFrame m_frame;
  const Vec3 m_margin;
  LeafLevel m_out;
  std::vector<std::uint32_t> m_crowded;                 // the top cells to nest
  std::vector<NestedLeaves> m_nestedLeaves;             // per crowded cell; empty if it stays unsplit
  tbb::enumerable_thread_specific<LeafArena> m_arenas;  // what m_nestedLeaves point into
  tbb::enumerable_thread_specific<LeafTriangleCounts> m_nestedCounts, m_unsplitCounts;
};

}  // namespace

std::optional<LeafLevel> buildLeafLevel(const TopBinning& in, const GridSettings& settings, bool nest, bool blocks) {
  return LeafLevelBuilder(in, settings, nest, blocks).build();
}

}  // namespace raygrid
