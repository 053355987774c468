// The light a scene without lights gets: where it comes from relative to the camera, and that it
// is added only when the scene has none.
#include "raygrid/scene/default_light.h"

#include <gtest/gtest.h>

#include <cmath>

namespace raygrid {
namespace {

// In the camera's own frame: forward, right and up from its dir and up.
void expectOverTheLeftShoulder(const CameraDesc& view) {
  const LightDesc l = defaultLight(view);
  const Vec3 forward = normalize(view.dir);
  const Vec3 right = normalize(cross(forward, view.up));
  const Vec3 up = cross(right, forward);
  EXPECT_EQ(l.kind, LightKind::Directional);
  EXPECT_NEAR(length(l.direction), 1.0, 1e-12);
  EXPECT_GT(dot(l.direction, forward), 0.8);  // mostly along the view: it lights what the camera sees
  EXPECT_LT(dot(l.direction, up), -0.2);      // travelling down: it comes from above
  EXPECT_GT(dot(l.direction, right), 0.1);    // and to the right: it comes from the left
  EXPECT_EQ(l.diffuse, Color(1, 1, 1));
  EXPECT_EQ(l.specular, Color(1, 1, 1));
}

TEST(DefaultLight, ComesFromOverTheCamerasLeftShoulder) {
  expectOverTheLeftShoulder(CameraDesc{});  // the framing camera's orientation
  CameraDesc turned;
  turned.dir = Vec3(1, 0, 0);
  turned.up = Vec3(0, 0, 2);  // not unit, as scene files write it
  expectOverTheLeftShoulder(turned);
  CameraDesc tilted;
  tilted.dir = Vec3(0.3, -0.8, 0.5);
  tilted.up = Vec3(0, 1, 0);  // not orthogonal to dir
  expectOverTheLeftShoulder(tilted);
}

TEST(DefaultLight, AnUpAlongTheViewStillGivesAUnitDirection) {
  CameraDesc straightDown;
  straightDown.dir = Vec3(0, -1, 0);
  straightDown.up = Vec3(0, 1, 0);
  const LightDesc l = defaultLight(straightDown);
  EXPECT_NEAR(length(l.direction), 1.0, 1e-12);
  EXPECT_GT(dot(l.direction, Vec3(0, -1, 0)), 0.8);
}

TEST(DefaultLight, AddedOnlyToAScenesWithoutLights) {
  SceneDesc unlit;
  unlit.hasCamera = true;
  unlit.camera.dir = Vec3(0, 0, 1);
  EXPECT_TRUE(addDefaultLight(unlit));
  ASSERT_EQ(unlit.lights.size(), 1u);
  EXPECT_GT(dot(unlit.lights[0].direction, Vec3(0, 0, 1)), 0.8);  // from the scene's own camera
  EXPECT_FALSE(addDefaultLight(unlit));                           // it has one now
  EXPECT_EQ(unlit.lights.size(), 1u);

  SceneDesc lit;
  lit.lights.push_back(LightDesc{});
  EXPECT_FALSE(addDefaultLight(lit));
  ASSERT_EQ(lit.lights.size(), 1u);
  EXPECT_EQ(lit.lights[0].kind, LightKind::Point);
}

}  // namespace
}  // namespace raygrid
