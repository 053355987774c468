// Rank 0's assembly of work units: in any arrival order it gives the film of one process, bit
// for bit; the pass order it keeps is what makes that so. Also the launch detection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <random>
#include <stdexcept>

#include "raygrid/distributed/launch_environment.h"
#include "raygrid/distributed/tile_assembler.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/render/shader.h"

using namespace raygrid;

namespace {

struct TestFrame {
  SceneDesc desc = loadScene(std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray");
  World world = World::build(desc);
  RenderSettings settings;
  TestFrame() {
    settings.width = 53;  // edge tiles of 5 columns and 8 rows
    settings.height = 40;
    settings.spp = 16;  // passes of 1, 1, 2, 4 and 8 samples
    settings.seed = 7;
    settings.threads = 2;
  }
  Camera camera() const { return Camera(desc.camera, settings.width, settings.height); }
};

// Every work unit of the frame, rendered on its own as a rank would render it.
std::vector<Renderer::TileSums> renderUnits(const TestFrame& f, const WorkPlan& plan) {
  Renderer renderer(f.world, f.settings);
  const Shader shader(f.world, f.settings);
  std::vector<Renderer::TileSums> units(std::size_t(plan.unitCount()));
  RenderStats stats;
  for (int i = 0; i < plan.unitCount(); ++i) {
    const WorkUnit u = plan.unit(i);
    EXPECT_TRUE(
        renderer.renderTileSums(f.camera(), u.tile, u.firstSample, u.endSample, shader, units[std::size_t(i)], stats));
  }
  return units;
}

}  // namespace

// A single-ray AOV is one sample a pixel whatever --spp says: one pass of work units, as the
// renderer itself plans it.
TEST(TileAssembler, SingleRayAovsArePlannedAsOnePass) {
  RenderSettings settings;
  settings.width = 53;
  settings.height = 40;
  settings.spp = 16;
  for (const Aov aov : {Aov::Depth, Aov::Cells, Aov::Tests, Aov::Normal, Aov::Albedo, Aov::Prim}) {
    settings.aov = aov;
    EXPECT_EQ(WorkPlan(settings).passCount(), 1) << int(aov);
    EXPECT_EQ(Renderer::samplesPerPixel(settings), 1) << int(aov);
  }
  settings.aov = Aov::Color;
  EXPECT_EQ(WorkPlan(settings).passCount(), 5);
  EXPECT_EQ(Renderer::samplesPerPixel(settings), 16);
}

TEST(TileAssembler, AnyArrivalOrderGivesTheFilmOfOneProcess) {
  const TestFrame f;
  Renderer single(f.world, f.settings);
  single.render(f.camera());
  const WorkPlan plan(f.settings);
  ASSERT_EQ(plan.passCount(), 5);
  ASSERT_EQ(plan.tileCount(), 4 * 3);
  const std::vector<Renderer::TileSums> units = renderUnits(f, plan);

  std::vector<int> order(std::size_t(plan.unitCount()));
  for (int i = 0; i < plan.unitCount(); ++i) order[std::size_t(i)] = i;
  std::mt19937 rng(1);
  for (int trial = 0; trial < 4; ++trial) {
    if (trial == 1) std::reverse(order.begin(), order.end());  // every tile's last pass first
    if (trial > 1) std::shuffle(order.begin(), order.end(), rng);
    TileAssembler assembler(plan);
    for (const int i : order) {
      EXPECT_FALSE(assembler.complete());
      assembler.add(i, units[std::size_t(i)]);
    }
    EXPECT_TRUE(assembler.complete());
    EXPECT_EQ(assembler.waiting(), 0u);
    EXPECT_EQ(assembler.passesComplete(), 5);
    EXPECT_EQ(assembler.samplesCommitted(), plan.sampleCount());
    EXPECT_EQ(assembler.film().resolve().pixels, single.film().resolve().pixels) << "trial " << trial;
    EXPECT_EQ(assembler.film().weights().pixels, single.film().weights().pixels) << "trial " << trial;
  }
}

TEST(TileAssembler, AddingInArrivalOrderWouldChangeTheImage) {
  // Without the assembler's ordering a pixel's passes are summed in another order and round
  // differently: this is why it holds early units back.
  const TestFrame f;
  Renderer single(f.world, f.settings);
  single.render(f.camera());
  const WorkPlan plan(f.settings);
  const std::vector<Renderer::TileSums> units = renderUnits(f, plan);
  Film naive(f.settings.width, f.settings.height);
  for (int i = plan.unitCount() - 1; i >= 0; --i)
    naive.commitTile(plan.unit(i).tile, units[std::size_t(i)].colour, units[std::size_t(i)].weight);
  EXPECT_NE(naive.resolve().pixels, single.film().resolve().pixels);
}

TEST(TileAssembler, HoldsAnEarlyPassBackAndCountsPassesInOrder) {
  const TestFrame f;
  const WorkPlan plan(f.settings);
  const std::vector<Renderer::TileSums> units = renderUnits(f, plan);
  TileAssembler assembler(plan);
  const int tiles = plan.tileCount();
  assembler.add(tiles + 3, units[std::size_t(tiles + 3)]);  // tile 3's second pass before its first
  EXPECT_EQ(assembler.waiting(), 1u);
  EXPECT_EQ(assembler.samplesCommitted(), 0u);
  assembler.add(3, units[3]);
  EXPECT_EQ(assembler.waiting(), 0u);
  EXPECT_EQ(assembler.samplesCommitted(), std::uint64_t(2 * plan.tilePixels(3)));
  for (int t = 0; t < tiles; ++t)
    if (t != 3) assembler.add(t, units[std::size_t(t)]);
  EXPECT_EQ(assembler.passesComplete(), 1);
  EXPECT_THROW(assembler.add(3, units[3]), std::runtime_error);  // twice
  EXPECT_THROW(assembler.add(plan.unitCount(), units[0]), std::runtime_error);
}

TEST(LaunchEnvironment, ReadsTheRankCountOfOpenMpiSlurmAndPmix) {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_STEP_NUM_TASKS", "PMIX_RANK",
                           "OMPI_COMM_WORLD_RANK", "PMI_RANK", "SLURM_PROCID"})
    unsetenv(name);
  EXPECT_EQ(launchedRankCount(), 1);
  EXPECT_EQ(launchedRank(), 0);
  setenv("OMPI_COMM_WORLD_SIZE", "4", 1);
  setenv("OMPI_COMM_WORLD_RANK", "3", 1);
  EXPECT_EQ(launchedRankCount(), 4);
  EXPECT_EQ(launchedRank(), 3);
  unsetenv("OMPI_COMM_WORLD_SIZE");
  unsetenv("OMPI_COMM_WORLD_RANK");
  setenv("SLURM_STEP_NUM_TASKS", "16", 1);
  EXPECT_EQ(launchedRankCount(), 16);
  setenv("SLURM_STEP_NUM_TASKS", "1", 1);
  setenv("PMIX_RANK", "2", 1);
  EXPECT_EQ(launchedRankCount(), 2);
  EXPECT_EQ(launchedRank(), 2);
  setenv("PMIX_RANK", "x", 1);
  EXPECT_EQ(launchedRankCount(), 1);
  unsetenv("PMIX_RANK");
  unsetenv("SLURM_STEP_NUM_TASKS");
}
