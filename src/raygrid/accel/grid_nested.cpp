// The nested level: per top cell a resolution, then each crowded cell's references binned into
// its own grid, in parallel over the top cells, and the leaves laid out after one prefix sum.
#include "raygrid/accel/grid_nested.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "raygrid/accel/grid_binner.h"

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

// Long primitives (the thin facets of a tessellated cylinder) lie in many nested cells each. A
// nested grid whose references, counted by their bounding boxes, would pass kMaxNestedGrowth
// times the cell's own is coarsened, every axis halved, until it does not: on rings_size7 the
// uncapped grids took 7 references per top-level one, 150 MiB and a 5.5 s build; capped at 16,
// 2.2 references, 45 MiB and 1.3 s, for 15 % slower rays (docs/grid.md).
GridResolution capNestedGrowth(const TopBinning& in, std::size_t c, GridResolution sub) {
  if (std::size_t(sub.nx) * sub.ny * sub.nz <= 1) return sub;
  // The boxes do not depend on the resolution: taken once, not at every halving.
  struct RefBox {
    Box box;
    double magnitude;
  };
  std::vector<RefBox> boxes;
  boxes.reserve(refCount(in, c));
  for (std::uint32_t i = in.offsets[c]; i < in.offsets[c + 1]; ++i) {
    const std::uint32_t ref = in.refs[i], index = ref & gridref::kIndexMask;
    const Box box = ref & gridref::kSphereBit ? in.spheres[index].bounds() : in.triangles[index].bounds();
    if (isFinite(box.lo) && isFinite(box.hi)) boxes.push_back({box, std::max(maxAbs(box.lo), maxAbs(box.hi))});
  }
  while (std::size_t(sub.nx) * sub.ny * sub.nz > 1) {
    const std::uint8_t n[3] = {std::uint8_t(sub.nx), std::uint8_t(sub.ny), std::uint8_t(sub.nz)};
    const Binner nested = nestedBinner(in, c, n);
    // The sum only grows: once past the cap, the rest cannot bring it back.
    const std::size_t cap = kMaxNestedGrowth * refCount(in, c);
    std::size_t estimate = 0;
    for (std::size_t k = 0; k < boxes.size() && estimate <= cap; ++k)
      estimate += nested.boxCells(boxes[k].box, boxes[k].magnitude);
    if (estimate <= cap) break;
    sub = {(sub.nx + 1) / 2, (sub.ny + 1) / 2, (sub.nz + 1) / 2};
  }
  return sub;
}

// One nested cell's references, grouped by leaf in key order (a stable counting sort); writes
// the per-leaf counts into counts[0, leaves).
std::vector<std::uint32_t> binNestedCell(const TopBinning& in, std::size_t c, const GridTopCell& tc,
                                         std::uint32_t* counts) {
  const Binner sub = nestedBinner(in, c, tc.n);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> binned;  // (leaf in this grid, reference)
  binned.reserve(2 * refCount(in, c));
  for (std::uint32_t i = in.offsets[c]; i < in.offsets[c + 1]; ++i) {
    const std::uint32_t ref = in.refs[i], index = ref & gridref::kIndexMask;
    const std::size_t first = binned.size();
    auto emit = [&](std::size_t l) { binned.emplace_back(std::uint32_t(l), ref); };
    if (ref & gridref::kSphereBit)
      sub.sphere(in.spheres[index], emit);
    else
      sub.triangle(in.triangles[index], emit);
    // Multi-cell now means in more than one leaf: several top cells, or several of these.
    if (binned.size() - first > 1)
      for (std::size_t k = first; k < binned.size(); ++k) binned[k].second |= gridref::kMultiCellBit;
  }
  const std::size_t n = std::size_t(tc.n[0]) * tc.n[1] * tc.n[2];
  std::vector<std::uint32_t> start(n + 1, 0);
  for (const auto& [l, ref] : binned) ++start[l + 1];
  for (std::size_t l = 0; l < n; ++l) {
    counts[l] = start[l + 1];
    start[l + 1] += start[l];
  }
  std::vector<std::uint32_t> out(binned.size());
  for (const auto& [l, ref] : binned) out[start[l]++] = ref;
  return out;
}

}  // namespace

std::optional<LeafLevel> buildLeafLevel(const TopBinning& in, const GridSettings& settings, bool nest) {
  const std::size_t cells = cellCount(in);
  LeafLevel out;
  out.top.assign(cells, GridTopCell{});
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 4096), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t c = range.begin(); c != range.end(); ++c) {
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

  // Per leaf its count first, then its start offset.
  BulkVector<std::uint32_t>& offsets = out.leafOffsets;
  offsets.assign(leaves + 1, 0);
  std::vector<std::vector<std::uint32_t>> nestedRefs(nestedCells.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nestedCells.size(), 16),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t k = range.begin(); k != range.end(); ++k) {
                        const GridTopCell& tc = out.top[nestedCells[k]];
                        nestedRefs[k] = binNestedCell(in, nestedCells[k], tc, &offsets[tc.firstLeaf]);
                      }
                    });
  for (std::size_t c = 0; c < cells; ++c)
    if (unsplit(out.top[c])) offsets[out.top[c].firstLeaf] = std::uint32_t(refCount(in, c));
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

  // Room for a repeated triangle per leaf (grid_leaf_pairs.h pads the leaves in place).
  out.leafRefs.reserve(total + leaves);
  out.leafRefs.resize(total);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, 4096), [&](const tbb::blocked_range<std::size_t>& range) {
    for (std::size_t c = range.begin(); c != range.end(); ++c)
      if (unsplit(out.top[c]))
        std::copy(in.refs.begin() + in.offsets[c], in.refs.begin() + in.offsets[c + 1],
                  out.leafRefs.begin() + offsets[out.top[c].firstLeaf]);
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
