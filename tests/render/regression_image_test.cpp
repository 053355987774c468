// Image REGRESSION test, not a proof of correctness: the default scene at 64x48, 4 spp, seed 1
// must still render as the stored PFM did. Correctness lives in the closed-form tests beside it.
//
// When a change is meant to alter the picture, look at the new render, then regenerate with
//   tools/update-regression.sh
// and say why in the commit. Tolerance: 1e-5 per channel, a few float ulps of the PFM's storage,
// so that only a real change of the rendered values fails.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "raygrid/accel/world.h"
#include "raygrid/io/image_io.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/render/renderer.h"

using namespace raygrid;

TEST(RegressionImage, DefaultSceneStillRendersAsStored) {
  const std::string dir = RAYGRID_SOURCE_DIR;
  const Image reference = loadPfm(dir + "/tests/data/regression/default_64x48_spp4_seed1.pfm");
  const SceneDesc desc = loadScene(dir + "/scenes/default.ray");
  const World world = World::build(desc);
  RenderSettings s;
  s.width = 64;
  s.height = 48;
  s.spp = 4;
  s.seed = 1;
  Renderer r(world, s);
  r.render(Camera(desc.camera, s.width, s.height));
  const Image img = r.snapshot();
  ASSERT_EQ(img.width, reference.width);
  ASSERT_EQ(img.height, reference.height);
  int differing = 0;
  double worst = 0;
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double d = std::abs(double(float(img.pixels[i][c])) - reference.pixels[i][c]);
      worst = std::max(worst, d);
      differing += d > 1e-5;
    }
  EXPECT_EQ(differing, 0) << "worst channel difference " << worst;
}
