// The viewer's coarse passes: a film shows a tile's preview only where it has no sample yet,
// a render with previews ends on exactly the image of one without them, for any threads, and a
// map's coarse pictures are of the map.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "raygrid/render/film.h"
#include "scene_builders.h"

using namespace raygrid;
using namespace raygrid::test;

namespace {

RenderedFile renderDefault(bool previews, int threads) {
  RenderSettings s;
  s.width = 70;  // not a multiple of the tile or block size: partial tiles and blocks
  s.height = 45;
  s.spp = 2;
  s.threads = threads;
  s.previewPasses = previews;
  return renderFile(defaultScenePath(), s);
}

}  // namespace

TEST(PreviewPasses, FilmShowsAPreviewOnlyWhereATileHasNoSample) {
  Film film(20, 18);  // 2 x 2 tiles, three of them partial
  film.enablePreviews();
  Color preview[Film::kTileSize * Film::kTileSize];
  for (auto& c : preview) c = Color(0.25);
  for (int t = 0; t < film.tileCount(); ++t) film.commitPreview(t, preview);
  Color colour[Film::kTileSize * Film::kTileSize];
  double weight[Film::kTileSize * Film::kTileSize];
  for (int i = 0; i < Film::kTileSize * Film::kTileSize; ++i) {
    colour[i] = Color(1.5);
    weight[i] = 2;
  }
  film.commitTile(1, colour, weight);  // the top-right tile, 4 x 16 pixels
  Image kept;
  film.resolveChanged(kept);
  const Image img = film.resolve();
  EXPECT_TRUE(sameBytes(kept, img));
  for (int y = 0; y < 18; ++y)
    for (int x = 0; x < 20; ++x) EXPECT_EQ(img.at(x, y).x, (x >= 16 && y < 16) ? 0.75 : 0.25) << x << "," << y;
  film.clear();  // previews go with the samples
  film.resolveChanged(kept);
  for (const Color& c : kept.pixels) EXPECT_EQ(c.x, 0.0);
}

TEST(PreviewPasses, TheFinishedImageIsTheSameBytesWithOrWithoutThem) {
  const RenderedFile plain = renderDefault(false, 1);
  const RenderedFile previewed = renderDefault(true, 1);
  EXPECT_TRUE(sameBytes(plain.image, previewed.image));
  EXPECT_EQ(previewed.progress.previewsDone, 3);
  EXPECT_EQ(previewed.progress.previewsTotal, 3);
  EXPECT_EQ(plain.progress.previewsTotal, 0);
  EXPECT_GE(previewed.progress.firstPictureMs, 0.0);
  EXPECT_TRUE(sameBytes(previewed.image, renderDefault(true, 2).image));
}

// The coarse passes of shaded colour are the first pass's own samples of a lattice of pixels:
// they add no eye ray, every pixel gets each sample once (the films' weights are the same bytes),
// and after the first coarse pass exactly the pixels of the coarsest lattice have a sample.
TEST(PreviewPasses, CoarsePassesAreTheFirstPassesSamples) {
  SceneDesc desc = loadScene(defaultScenePath());
  addDefaultLight(desc);
  const World world = World::build(desc);
  const Camera camera(sceneCamera(desc, world.bounds(), 70.0 / 45.0), 70, 45);
  RenderSettings s;
  s.width = 70;
  s.height = 45;
  s.spp = 2;
  s.threads = 2;
  // Ray by ray and in packets (the lattices' 4×4 blocks): the same rays and bytes either way.
  for (const bool packets : {false, true}) {
    s.packets = packets;
    s.previewPasses = false;
    Renderer plain(world, s);
    plain.render(camera);
    s.previewPasses = true;
    Renderer previewed(world, s);
    previewed.render(camera);
    EXPECT_EQ(previewed.stats().rays[int(RayKind::Eye)], plain.stats().rays[int(RayKind::Eye)]) << packets;
    EXPECT_EQ(previewed.stats().totalRays(), plain.stats().totalRays()) << packets;
    EXPECT_TRUE(sameBytes(previewed.film().weights(), plain.film().weights())) << packets;
    EXPECT_TRUE(sameBytes(previewed.snapshot(), plain.snapshot())) << packets;
    EXPECT_EQ(previewed.progress().samplesDone, previewed.progress().samplesTotal) << packets;
    if (packets) {
      s.packets = false;
      Renderer single(world, s);
      single.render(camera);
      EXPECT_TRUE(sameBytes(previewed.snapshot(), single.snapshot()));
    }
  }

  s.packets = true;
  // Held after the first coarse pass: its lattice has every sample, the next one's lattice may
  // have some (its pass may have begun), no other pixel has any (tiles start on the lattices).
  s.threads = 1;
  s.width = 640;  // long enough to be paused in
  s.height = 480;
  Renderer held(world, s);
  held.start(Camera(sceneCamera(desc, world.bounds(), 640.0 / 480.0), 640, 480));
  while (held.progress().previewsDone < 1 && !held.progress().finished) std::this_thread::yield();
  held.pause();
  const RenderProgress p = held.progress();
  const Image w = held.film().weights();
  held.resume();
  held.stop();
  ASSERT_EQ(p.passesDone, 0);
  std::uint64_t onLattice = 0;
  for (int y = 0; y < w.height; ++y)
    for (int x = 0; x < w.width; ++x) {
      const bool sampled = w.at(x, y).x > 0;
      if (x % 8 == 0 && y % 8 == 0) {
        ++onLattice;
        ASSERT_TRUE(sampled) << x << "," << y;
      } else if (x % 4 != 0 || y % 4 != 0) {
        ASSERT_FALSE(sampled) << x << "," << y;
      }
    }
  EXPECT_GE(p.samplesDone, onLattice);
}

// Every pixel of a tile in exactly one of the coarse passes' subsets and the first pass's, and
// each subset's count its pixels', whole and edge tiles alike.
TEST(PreviewPasses, PixelSubsetsPartitionATile) {
  const PixelSubset subsets[] = {{8, false}, {4, true}, {2, true}, {1, true}};
  for (int w = 1; w <= Film::kTileSize; ++w)
    for (int h = 1; h <= Film::kTileSize; ++h) {
      for (const PixelSubset& s : subsets) {
        int in = 0;
        for (int y = 0; y < h; ++y)
          for (int x = 0; x < w; ++x) in += s.contains(x, y);
        ASSERT_EQ(s.count(w, h), in) << s.step << " " << w << "x" << h;
      }
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          int owners = 0;
          for (const PixelSubset& s : subsets) owners += s.contains(x, y);
          ASSERT_EQ(owners, 1) << x << "," << y;
          ASSERT_TRUE(PixelSubset{}.contains(x, y));
        }
      ASSERT_EQ(PixelSubset{}.count(w, h), w * h);
    }
}

TEST(PreviewPasses, AMapsCoarsePicturesShowTheMap) {
  SceneDesc desc = loadScene(defaultScenePath());
  addDefaultLight(desc);
  const World world = World::build(desc);
  RenderSettings s;
  s.width = 1024;  // a full pass long enough to be paused in
  s.height = 768;
  s.threads = 1;
  s.previewPasses = true;
  s.aov = Aov::Normal;
  Renderer r(world, s);
  r.start(Camera(sceneCamera(desc, world.bounds(), double(s.width) / s.height), s.width, s.height));
  while (r.progress().previewsDone < 3 && !r.progress().finished) std::this_thread::yield();
  r.pause();
  const Image coarse = r.snapshot();
  r.resume();
  r.wait();
  const Image full = r.snapshot();
  ASSERT_EQ(coarse.pixels.size(), full.pixels.size());
  std::size_t fromPreviews = 0;
  for (std::size_t i = 0; i < coarse.pixels.size(); ++i) {
    const Color& c = coarse.pixels[i];
    // A normal is of unit length, a miss 0; a shaded colour is neither.
    EXPECT_TRUE(c == Color(0.0) || std::abs(length(c) - 1) < 1e-9) << i;
    if (!(c == full.pixels[i])) ++fromPreviews;
  }
  EXPECT_GT(fromPreviews, 0u);  // paused while coarse pixels were still shown
}
