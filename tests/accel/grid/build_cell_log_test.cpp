// The count pass's log: what a chunk pushes into its thread's arena reads back in order, however
// its entries fall across the arena's blocks, and the grid it replays into is the one binned twice.
#include <gtest/gtest.h>

#include <cstdint>
#include <span>
#include <vector>

#include "raygrid/accel/grid/build_cell_log.h"
#include "raygrid/accel/grid/grid.h"
#include "test_scenes.h"

namespace raygrid {
namespace {

TEST(CellLog, ChunksReadBackInOrderAcrossBlocks) {
  // Chunks of 1 to about 70,000 entries: the arena's first blocks hold 16,384 and 32,768, so
  // chunks start mid-block, end mid-block and span several blocks.
  CellLogArena arena;
  std::vector<std::vector<std::span<const std::uint32_t>>> logs(40);
  std::vector<std::vector<std::uint32_t>> expected(logs.size());
  std::uint32_t next = 0;
  for (std::size_t j = 0; j < logs.size(); ++j) {
    arena.begin(logs[j]);
    const std::size_t n = 1 + (j * j * 997) % 70'000;
    for (std::size_t k = 0; k < n; ++k) {
      arena.push(next);
      expected[j].push_back(next++);
    }
    arena.back() |= 0x80000000u;
    expected[j].back() |= 0x80000000u;
    arena.end();
  }
  ASSERT_GT(next, 1'000'000u);  // past the largest block, so every block size is used
  for (std::size_t j = 0; j < logs.size(); ++j) {
    CellLogReader reader(logs[j]);
    std::size_t total = 0;
    for (const auto& stretch : logs[j]) total += stretch.size();
    ASSERT_EQ(total, expected[j].size()) << "chunk " << j;
    for (std::size_t k = 0; k < expected[j].size(); ++k) ASSERT_EQ(reader.next(), expected[j][k]) << j << " " << k;
  }
}

TEST(CellLog, ReplayedGridIsTheGridBinnedTwice) {
  // 6000 triangles of a tenth of the box in a 48³ grid: some 28 cells each, so the chunks of 1024
  // primitives a thread bins log some 29,000 cells each, more than its first two blocks hold. A
  // memory limit with room for the references but not for the log beside them makes the fill
  // pass bin again instead; both grids must hold the same cells.
  const auto scene = testing::randomTriangles(6000, 0.1, 11);
  const GridResolution res{48, 48, 48};
  const std::size_t cells = std::size_t(res.nx) * res.ny * res.nz;
  Grid logged;
  logged.build(scene.triangles, scene.spheres, GridSettings{res, std::size_t(1) << 30, 0, 0});
  const std::size_t refs = logged.occupancy().totalRefs;
  ASSERT_GT(refs, 3 * (16'384u + 32'768u));
  Grid binnedTwice;
  binnedTwice.build(scene.triangles, scene.spheres,
                    GridSettings{res, twoLevelMemoryBytes(cells, cells, 0) + 6 * refs, 0, 0});
  ASSERT_EQ(binnedTwice.occupancy().totalRefs, refs);
  for (int z = 0; z < res.nz; ++z)
    for (int y = 0; y < res.ny; ++y)
      for (int x = 0; x < res.nx; ++x)
        ASSERT_EQ(binnedTwice.cell(x, y, z), logged.cell(x, y, z)) << x << " " << y << " " << z;
}

}  // namespace
}  // namespace raygrid
