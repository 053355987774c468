// Grid queries: nearest hit and occlusion over the DDA walk, plus occupancy and memory figures.
#include "raygrid/accel/grid/grid.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <type_traits>

#include "raygrid/accel/grid/walk_visitors.h"

namespace raygrid {

using gridvisit::AnyVisitor;
using gridvisit::NearestVisitor;

std::optional<Hit> Grid::intersect(const Ray& r, double tmax, TraversalStats* stats) const {
  NearestVisitor visit(leafView(), m_triangles.data(), m_spheres.data(), r, tmax);
  if (!(tmax > 0) || !isFinite(r.origin) || !isFinite(r.dir)) return std::nullopt;
  for (std::uint32_t ref : m_outliers) visit.test(ref);
  walk(r, tmax, visit);
  if (stats) {
    stats->cellsVisited += visit.cells;
    stats->primTests += visit.tests;
  }
  if (!visit.found) return std::nullopt;
  return visit.best;
}

bool Grid::occluded(const Ray& r, double tmax, TraversalStats* stats) const {
  AnyVisitor visit(leafView(), m_triangles.data(), m_spheres.data(), r, tmax);
  if (!(tmax > 0) || !isFinite(r.origin) || !isFinite(r.dir)) return false;
  for (std::uint32_t ref : m_outliers)
    if (visit.test(ref)) break;
  if (!visit.hit) walk(r, tmax, visit);
  if (stats) {
    stats->cellsVisited += visit.cells;
    stats->primTests += visit.tests;
  }
  return visit.hit;
}

std::size_t Grid::memoryBytes() const {
  return m_distance.size() + m_top.size() * sizeof(GridTopCell) +
         (m_leafOffsets.size() + m_leafRefs.size() + m_outliers.size()) * sizeof(std::uint32_t) +
         m_quads.size() * sizeof(TriangleQuad);
}

GridStats Grid::occupancy() const {
  GridStats s;
  s.cells = cellCount();
  s.totalRefs = m_topRefs;
  s.maxRefsPerCell = m_maxTopRefs;
  s.multiCellPrims = m_multiCellPrims;
  s.outliers = m_outliers.size();
  s.nestedGrids = m_nestedGrids;
  if (m_topRefs > 0)
    s.nonEmptyCells = std::size_t(std::count(m_distance.begin(), m_distance.begin() + std::ptrdiff_t(s.cells), 0));
  s.leafCells = m_leafOffsets.empty() ? 0 : m_leafOffsets.size() - 1;
  s.leafRefs = m_leafRefs.size() - 2 * m_blockedLeaves;
  for (std::size_t l = 0; l < s.leafCells; ++l) {
    const auto [begin, end] = leafRefRange(l);
    s.maxRefsPerLeaf = std::max<std::size_t>(s.maxRefsPerLeaf, end - begin);
  }
  s.leafBlocks = m_quads.size();
  s.leafBlockBytes = m_quads.size() * sizeof(TriangleQuad);
  s.minTrianglesPerBlockedLeaf = m_minBlockedLeafTriangles;
  s.meanRefsPerCell = s.cells ? double(s.totalRefs) / double(s.cells) : 0;
  s.meanRefsPerNonEmptyCell = s.nonEmptyCells ? double(s.totalRefs) / double(s.nonEmptyCells) : 0;
  return s;
}

namespace {

// FNV-1a over the bytes in order: a change anywhere, or a swap of two references, changes it.
class DigestSink {
 public:
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) m_h = (m_h ^ p[i]) * 0x100000001b3ull;
  }
  template <class T>
  void value(const T& v) {
    static_assert(std::has_unique_object_representations_v<T> || std::is_floating_point_v<T>);
    bytes(&v, sizeof v);
  }
  template <class T>
  void array(const T* data, std::size_t n) {
    value(std::uint64_t(n));
    bytes(data, n * sizeof(T));
  }
  std::uint64_t done() const { return m_h ^ (m_h >> 29); }

 private:
  std::uint64_t m_h = 0xcbf29ce484222325ull;
};

}  // namespace

std::uint64_t Grid::digest() const {
  DigestSink sink;
  for (const int n : {m_res.nx, m_res.ny, m_res.nz}) sink.value(n);
  for (const Vec3& v : {m_bounds.lo, m_bounds.hi, m_cellSize, m_invCellSize, m_boxFrameGrowth, m_boxStep})
    for (int a = 0; a < 3; ++a) sink.value(v[a]);
  sink.array(m_distance.data(), m_distance.size());
  // Field by field: a record's padding bytes are never written.
  sink.value(std::uint64_t(m_top.size()));
  for (const GridTopCell& tc : m_top) {
    sink.value(tc.firstLeaf);
    sink.bytes(tc.n, sizeof tc.n);
    sink.bytes(tc.box, sizeof tc.box);
  }
  sink.array(m_leafOffsets.data(), m_leafOffsets.size());
  sink.array(m_leafRefs.data(), m_leafRefs.size());
  sink.value(std::uint64_t(m_quads.size()));
  for (const TriangleQuad& q : m_quads)
    for (const auto* rows : {&q.e1, &q.e2, &q.p0})
      for (const auto& row : *rows)
        for (const double x : row) sink.value(x);
  sink.array(m_outliers.data(), m_outliers.size());
  for (const std::size_t n : {m_blockedLeaves, std::size_t(m_minBlockedLeafTriangles), m_nestedGrids, m_topRefs,
                              m_maxTopRefs, m_multiCellPrims})
    sink.value(std::uint64_t(n));
  return sink.done();
}

int Grid::emptyDistance(int x, int y, int z, int octant) const {
  if (m_distance.empty() || x < 0 || y < 0 || z < 0 || x >= m_res.nx || y >= m_res.ny || z >= m_res.nz) return 255;
  return m_distance[std::size_t(octant & 7) * cellCount() + topIndex(x, y, z)];
}

std::pair<std::uint32_t, std::uint32_t> Grid::leafRefRange(std::size_t leaf) const {
  const std::uint32_t first = m_leafOffsets[leaf];
  const std::uint32_t begin = (first & gridleaf::kOffsetMask) + (first & gridleaf::kBlocked ? 2 : 0);
  return {begin, m_leafOffsets[leaf + 1] & gridleaf::kOffsetMask};
}

GridResolution Grid::nestedResolution(int x, int y, int z) const {
  if (m_top.empty() || x < 0 || y < 0 || z < 0 || x >= m_res.nx || y >= m_res.ny || z >= m_res.nz) return {};
  const GridTopCell& tc = m_top[topIndex(x, y, z)];
  return {tc.n[0], tc.n[1], tc.n[2]};
}

std::vector<std::uint32_t> Grid::cell(int x, int y, int z) const {
  const GridResolution n = nestedResolution(x, y, z);
  std::vector<std::uint32_t> keys;
  if (n.nx == 0) return keys;
  const std::uint32_t first = m_top[topIndex(x, y, z)].firstLeaf;
  const std::uint32_t leaves = std::uint32_t(n.nx * n.ny * n.nz);
  for (std::uint32_t l = first; l < first + leaves; ++l) {
    const auto [begin, end] = leafRefRange(l);
    for (std::uint32_t i = begin; i < end; ++i) keys.push_back(gridref::key(m_leafRefs[i]));
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return keys;
}

}  // namespace raygrid
