// Navigation math of the viewer: every operation keeps its stated invariant (pivot fixed under
// orbit and dolly, moved with the eye under pan and fly, no roll, clamped elevation).
#ifdef RAYGRID_HAVE_VIEWER
#include "raygrid/viewer/camera_controller.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace raygrid {
namespace {

constexpr double kEps = 1e-9;

void expectNear(const Vec3& a, const Vec3& b, double eps = 1e-9) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

Box unitBox() {
  Box b;
  b.extend(Vec3{-1, -1, -1});
  b.extend(Vec3{1, 1, 1});
  return b;
}

CameraDesc homeCamera() {
  CameraDesc c;
  c.eye = {0, 0, 5};
  c.dir = {0, 0, -1};
  c.up = {0, 1, 0};
  c.halfAngle = 0.4;
  return c;
}

TEST(CameraController, StartsAtTheSceneCameraWithThePivotAtTheSceneCentre) {
  const CameraController cc(homeCamera(), unitBox());
  expectNear(cc.eye(), {0, 0, 5});
  expectNear(cc.forward(), {0, 0, -1});
  expectNear(cc.pivot(), {0, 0, 0});
  EXPECT_NEAR(cc.pivotDistance(), 5, kEps);
  EXPECT_NEAR(cc.camera().halfAngle, 0.4, kEps);
}

TEST(CameraController, OrbitKeepsThePivotAndItsDistance) {
  CameraController cc(homeCamera(), unitBox());
  cc.orbit(37, -12, 256, 256);
  cc.orbit(-80, 40, 256, 256);
  expectNear(cc.pivot(), {0, 0, 0});
  EXPECT_NEAR(length(cc.eye() - cc.pivot()), 5, kEps);
  expectNear(normalize(cc.pivot() - cc.eye()), cc.forward());
}

TEST(CameraController, DragAcrossTheWholeWidthTurnsHalfWayRound) {
  CameraController cc(homeCamera(), unitBox());
  cc.orbit(256, 0, 256, 256);
  expectNear(cc.eye(), {0, 0, -5}, 1e-9);
  expectNear(cc.forward(), {0, 0, 1}, 1e-9);
}

TEST(CameraController, OrbitNeverRollsTheHorizon) {
  CameraController cc(homeCamera(), unitBox());
  for (int i = 0; i < 20; ++i) cc.orbit(13 * i, 7 - i, 200, 100);
  EXPECT_NEAR(dot(cc.right(), Vec3{0, 1, 0}), 0, kEps);
  EXPECT_NEAR(dot(cc.up(), cc.forward()), 0, kEps);
  EXPECT_GT(dot(cc.up(), Vec3{0, 1, 0}), 0);
}

TEST(CameraController, ElevationIsClampedShortOfStraightUp) {
  CameraController cc(homeCamera(), unitBox());
  cc.look(0, 10);
  EXPECT_NEAR(std::asin(dot(cc.forward(), Vec3{0, 1, 0})), CameraController::kMaxElevation, 1e-9);
  cc.look(0, -20);
  EXPECT_NEAR(std::asin(dot(cc.forward(), Vec3{0, 1, 0})), -CameraController::kMaxElevation, 1e-9);
  EXPECT_TRUE(isFinite(cc.camera().up));
}

TEST(CameraController, LookTurnsAboutTheEyeAndPositiveYawTurnsLeft) {
  CameraController cc(homeCamera(), unitBox());
  cc.look(std::numbers::pi / 2, 0);
  expectNear(cc.eye(), {0, 0, 5});
  expectNear(cc.forward(), {-1, 0, 0});
  // The pivot is carried along: it stays in front at the same distance.
  expectNear(cc.pivot(), {-5, 0, 5});
}

TEST(CameraController, PanMovesEyeAndPivotTogetherSoThePivotFollowsTheMouse) {
  CameraController cc(homeCamera(), unitBox());
  const int height = 200;
  cc.pan(50, 0, height);
  // Dragging right moves the scene right: the camera goes left by the world width of 50 pixels
  // at the pivot's depth.
  const double worldPerPixel = 2 * 5 * std::tan(0.4) / height;
  expectNear(cc.eye(), {-50 * worldPerPixel, 0, 5});
  expectNear(cc.pivot(), {-50 * worldPerPixel, 0, 0});
  cc.pan(0, 20, height);
  EXPECT_NEAR(cc.eye().y, 20 * worldPerPixel, kEps);
  expectNear(cc.forward(), {0, 0, -1});
}

TEST(CameraController, DollyApproachesThePivotWithoutReachingIt) {
  CameraController cc(homeCamera(), unitBox());
  cc.dolly(1);
  EXPECT_NEAR(cc.pivotDistance(), 5 * CameraController::kDollyFactor, kEps);
  expectNear(cc.pivot(), {0, 0, 0});
  cc.dolly(-2);
  EXPECT_NEAR(cc.pivotDistance(), 5 / CameraController::kDollyFactor, kEps);
  cc.dolly(10000);
  EXPECT_GT(cc.pivotDistance(), 0);
  EXPECT_TRUE(isFinite(cc.eye()));
}

TEST(CameraController, FlyMovesBySpeedAlongTheCameraAxes) {
  CameraController cc(homeCamera(), unitBox());
  const double v = cc.speed();
  EXPECT_NEAR(v, length(Vec3{2, 2, 2}) * 0.02, kEps);
  cc.fly(1, 0, 0);
  expectNear(cc.eye(), {0, 0, 5 - v});
  cc.fly(0, 2, 0);
  expectNear(cc.eye(), {2 * v, 0, 5 - v});
  cc.fly(0, 0, -1);
  expectNear(cc.eye(), {2 * v, -v, 5 - v});
  expectNear(cc.pivot() - cc.eye(), Vec3{0, 0, -5});
}

TEST(CameraController, SpeedKeysScaleTheSpeedAndResetRestoresIt) {
  CameraController cc(homeCamera(), unitBox());
  const double v = cc.speed();
  cc.faster();
  cc.faster();
  EXPECT_NEAR(cc.speed(), v * CameraController::kSpeedFactor * CameraController::kSpeedFactor, kEps);
  cc.slower();
  EXPECT_NEAR(cc.speed(), v * CameraController::kSpeedFactor, kEps);
  cc.reset();
  EXPECT_NEAR(cc.speed(), v, kEps);
}

TEST(CameraController, ResetReturnsToTheSceneCamera) {
  CameraController cc(homeCamera(), unitBox());
  cc.orbit(30, 20, 100, 100);
  cc.fly(3, 1, 2);
  cc.dolly(4);
  cc.reset();
  const CameraDesc c = cc.camera();
  expectNear(c.eye, {0, 0, 5});
  expectNear(c.dir, {0, 0, -1});
  expectNear(c.up, {0, 1, 0});
  EXPECT_NEAR(c.halfAngle, 0.4, kEps);
}

TEST(CameraController, FrameAllPutsEveryCornerOfTheBoxInView) {
  CameraController cc(homeCamera(), unitBox());
  cc.orbit(40, 25, 100, 100);
  cc.fly(30, -12, 4);
  Box box;
  box.extend(Vec3{10, 0, -3});
  box.extend(Vec3{14, 2, 1});
  for (double aspect : {0.5, 1.0, 2.0}) {
    cc.frameAll(box, aspect);
    expectNear(cc.pivot(), box.center());
    const double tanY = std::tan(cc.halfAngle()), tanX = tanY * aspect;
    for (int i = 0; i < 8; ++i) {
      const Vec3 corner{i & 1 ? box.hi.x : box.lo.x, i & 2 ? box.hi.y : box.lo.y, i & 4 ? box.hi.z : box.lo.z};
      const Vec3 v = corner - cc.eye();
      const double depth = dot(v, cc.forward());
      ASSERT_GT(depth, 0);
      EXPECT_LE(std::abs(dot(v, cc.right())) / depth, tanX + 1e-9) << "aspect " << aspect;
      EXPECT_LE(std::abs(dot(v, cc.up())) / depth, tanY + 1e-9) << "aspect " << aspect;
    }
  }
}

TEST(CameraController, FrameAllOfAnEmptyBoxLeavesTheCamera) {
  CameraController cc(homeCamera(), Box{});
  cc.frameAll(Box{}, 1.0);
  expectNear(cc.eye(), {0, 0, 5});
  EXPECT_TRUE(isFinite(cc.pivot()));
}

TEST(CameraController, AnUpHintParallelToTheViewStillGivesAFrame) {
  CameraDesc c = homeCamera();
  c.up = {0, 0, 1};
  CameraController cc(c, unitBox());
  EXPECT_TRUE(isFinite(cc.camera().up));
  EXPECT_NEAR(dot(cc.camera().up, cc.forward()), 0, kEps);
  cc.orbit(10, 10, 100, 100);
  EXPECT_TRUE(isFinite(cc.eye()));
}

}  // namespace
}  // namespace raygrid

#else
#include <gtest/gtest.h>
TEST(CameraController, Skipped) { GTEST_SKIP() << "this build has no viewer"; }
#endif  // RAYGRID_HAVE_VIEWER
