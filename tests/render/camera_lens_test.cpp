// The camera's overrides (look-from, look-at, up, field of view) and its thin lens: rays that
// meet on the plane of focus, blur away from it, and images identical for any thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "../io/ray_test_support.h"
#include "raygrid/cli/camera_options.h"
#include "raygrid/io/ray_reader.h"
#include "raygrid/render/camera.h"
#include "scene_builders.h"

using namespace raygrid;
using namespace raygrid::test;

namespace {

TEST(CameraOverrides, LookFromLookAtUpAndFovReplaceTheScenes) {
  CameraDesc scene;
  scene.eye = {5, 5, 5};
  scene.angleSpansPixelCentres = true;
  CameraOverrides o;
  o.lookFrom = Vec3(0, 0, 10);
  o.lookAt = Vec3(0, 0, 4);
  o.up = Vec3(1, 0, 0);
  o.fovDegrees = 90;
  const CameraDesc c = applyCameraOverrides(scene, o, Box{});
  EXPECT_EQ(c.eye, Vec3(0, 0, 10));
  EXPECT_EQ(c.dir, Vec3(0, 0, -1));
  EXPECT_EQ(c.up, Vec3(1, 0, 0));
  EXPECT_DOUBLE_EQ(c.halfAngle, std::numbers::pi / 4);
  EXPECT_FALSE(c.angleSpansPixelCentres);
  EXPECT_EQ(c.lensRadius, 0);
}

TEST(CameraOverrides, AnApertureFocusesOnTheLookAtPointUnlessToldOtherwise) {
  CameraOverrides o;
  o.lookFrom = Vec3(0, 0, 10);
  o.lookAt = Vec3(0, 3, 6);
  o.lensRadius = 0.25;
  const CameraDesc c = applyCameraOverrides(CameraDesc{}, o, Box{});
  EXPECT_DOUBLE_EQ(c.lensRadius, 0.25);
  EXPECT_NEAR(c.focusDistance, 5, 1e-12);
  o.focusDistance = 2;
  EXPECT_DOUBLE_EQ(applyCameraOverrides(CameraDesc{}, o, Box{}).focusDistance, 2);
}

TEST(CameraOverrides, DegenerateViewsAreRefused) {
  CameraOverrides atEye;
  atEye.lookAt = Vec3(0, 0, 0);
  EXPECT_THROW(applyCameraOverrides(CameraDesc{}, atEye, Box{}), std::invalid_argument);
  CameraOverrides upAlongView;
  upAlongView.up = Vec3(0, 0, -2);
  EXPECT_THROW(applyCameraOverrides(CameraDesc{}, upAlongView, Box{}), std::invalid_argument);
}

TEST(CameraOverrides, VectorsAreThreeCommaSeparatedNumbers) {
  EXPECT_EQ(parseVec3("1,-2.5,3e1"), Vec3(1, -2.5, 30));
  EXPECT_FALSE(parseVec3("1,2"));
  EXPECT_FALSE(parseVec3("1,2,3,4"));
  EXPECT_FALSE(parseVec3("1, 2,3"));
  EXPECT_FALSE(parseVec3("a,b,c"));
}

TEST(ThinLens, EveryLensRayMeetsThePinholeRayOnThePlaneOfFocus) {
  CameraDesc d = lookAt({1, 2, 3}, {0, 0, -4}, 0.4);
  d.lensRadius = 0.5;
  d.focusDistance = 6;
  const Camera lens(d, 64, 48);
  CameraDesc p = d;
  p.lensRadius = 0;
  const Camera pinhole(p, 64, 48);
  for (double fx : {0.5, 20.25, 63.5})
    for (double fy : {0.5, 30.0}) {
      const Ray centre = pinhole.ray(fx, fy);
      const Vec3 focus = centre.at(d.focusDistance / dot(centre.dir, pinhole.forward()));
      for (double u : {0.0, 0.3, 0.99})
        for (double v : {0.1, 0.7}) {
          const Ray r = lens.ray(fx, fy, Vec2{u, v});
          EXPECT_LE(length(r.origin - d.eye), d.lensRadius + 1e-12);
          EXPECT_NEAR(dot(r.origin - d.eye, lens.forward()), 0, 1e-12);  // the lens is perpendicular to the view
          const double t = dot(focus - r.origin, r.dir);
          EXPECT_LT(length(r.at(t) - focus), 1e-9);
        }
      EXPECT_EQ(pinhole.ray(fx, fy, Vec2{0.3, 0.7}).origin, d.eye);  // a pinhole ignores the lens sample
    }
}

// A bright square in focus and a bright square far behind it, over black.
SceneDesc twoSquares() {
  SceneDesc s;
  s.materials.push_back(emissive({1, 1, 1}));
  addQuad(s, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, 0);
  addQuad(s, {3, -3, -30}, {13, -3, -30}, {13, 7, -30}, {3, 7, -30}, 0);
  return s;
}

// Pixels strictly between 0 and 1: the blurred edges.
int partialPixels(const Image& image, int x0, int x1) {
  int n = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = x0; x < x1; ++x) n += image.at(x, y).x > 0.02 && image.at(x, y).x < 0.98;
  return n;
}

TEST(ThinLens, ImagesBlurOffTheFocusPlaneAndDoNotDependOnThreads) {
  const World w = World::build(twoSquares());
  CameraDesc cam = lookAt({0, 0, 5}, {0, 0, 0}, 0.6);
  RenderSettings s;
  s.width = 64;
  s.height = 64;
  s.spp = 16;
  const Image pinhole = renderImage(w, cam, s);
  cam.lensRadius = 1.0;
  cam.focusDistance = 5;
  s.threads = 1;
  const Image lens = renderImage(w, cam, s);
  s.threads = 3;
  const Image lens3 = renderImage(w, cam, s);
  for (std::size_t i = 0; i < lens.pixels.size(); ++i) ASSERT_EQ(lens.pixels[i], lens3.pixels[i]) << "pixel " << i;
  // The far square (right half of the image) blurs; the near one, in focus, keeps its edges.
  EXPECT_GT(partialPixels(lens, 40, 64), 4 * partialPixels(pinhole, 40, 64));
  EXPECT_LE(partialPixels(lens, 0, 32), partialPixels(pinhole, 0, 32) + 8);
}

TEST(ThinLens, TheRayCameraTakesALensAsTwoTrailingNumbers) {
  raygrid::testing::ScratchDir dir;
  const SceneDesc s = readRayFile(dir.write("a.ray", "#camera 0 0 5  0 0 -1  0 1 0  0.8  0.1 4.5\n"));
  EXPECT_DOUBLE_EQ(s.camera.lensRadius, 0.1);
  EXPECT_DOUBLE_EQ(s.camera.focusDistance, 4.5);
  EXPECT_NE(raygrid::testing::readError(dir.write("b.ray", "#camera 0 0 5  0 0 -1  0 1 0  0.8  -0.1 4.5\n"))
                .find("#camera: the lens radius must not be negative"),
            std::string::npos);
  EXPECT_NE(raygrid::testing::readError(dir.write("c.ray", "#camera 0 0 5  0 0 -1  0 1 0  0.8  0.1\n"))
                .find("or 12 with a lens"),
            std::string::npos);
}

}  // namespace
