// The framing camera's orientation: a three-quarter view from in front and above, turned so that
// a flat scene is never seen edge-on, with the default light following it.
#include <gtest/gtest.h>

#include <cmath>

#include "raygrid/render/camera.h"
#include "raygrid/scene/default_light.h"
#include "raygrid/scene/framing_view.h"

namespace raygrid {
namespace {

SceneDesc flatQuad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  SceneDesc s;
  TriangleDesc t;
  t.v[0].position = a, t.v[1].position = b, t.v[2].position = c;
  s.triangles.push_back(t);
  t.v[1].position = c, t.v[2].position = d;
  s.triangles.push_back(t);
  return s;
}

// The angle between the view and the plane with normal n, in radians.
double elevation(const CameraDesc& view, const Vec3& n) { return std::asin(std::abs(dot(normalize(view.dir), n))); }

TEST(FramingView, ThreeQuarterFromInFrontAndAbove) {
  const CameraDesc v = threeQuarterView();
  EXPECT_LT(v.dir.z, -0.5);  // looking into the scene from +z
  EXPECT_LT(v.dir.y, -0.3);  // from above
  EXPECT_LT(v.dir.x, -0.3);  // and from the right
  EXPECT_NEAR(length(v.dir), 1, 1e-12);
  EXPECT_NEAR(dot(v.up, Vec3(0, 1, 0)), 1, 1e-12);
}

TEST(FramingView, AFlatSceneIsNeverSeenEdgeOn) {
  const double s = 1;
  // A floor, and walls facing x and z, and a tilted plane containing the three-quarter view.
  const Vec3 d = -threeQuarterView().dir;
  const Vec3 side = normalize(cross(d, Vec3(0, 1, 0)));
  const Vec3 tiltedNormal = normalize(cross(d, side + Vec3(0, 0.3, 0)));
  const Vec3 u = normalize(cross(tiltedNormal, d)), w = d;
  struct Case {
    SceneDesc scene;
    Vec3 normal;
  } cases[] = {
      {flatQuad({-s, 0, -s}, {s, 0, -s}, {s, 0, s}, {-s, 0, s}), {0, 1, 0}},
      {flatQuad({0, -s, -s}, {0, s, -s}, {0, s, s}, {0, -s, s}), {1, 0, 0}},
      {flatQuad({-s, -s, 0}, {s, -s, 0}, {s, s, 0}, {-s, s, 0}), {0, 0, 1}},
      {flatQuad(-u - w, u - w, u + w, -u + w), tiltedNormal},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::PrintToString(c.normal.x) + " " + ::testing::PrintToString(c.normal.y));
    const CameraDesc v = framingView(c.scene);
    EXPECT_GE(elevation(v, c.normal), kMinFlatElevation - 1e-9);
    EXPECT_GT(length(cross(v.dir, v.up)), 0.1);  // a usable up
    // The default light of the scene follows the framing camera.
    const LightDesc light = defaultLight(c.scene);
    const LightDesc expected = defaultLight(v);
    EXPECT_NEAR(length(light.direction - expected.direction), 0, 1e-12);
    // It lights the side the camera sees.
    const Vec3 facing = dot(c.normal, v.dir) < 0 ? c.normal : -c.normal;
    EXPECT_LT(dot(light.direction, facing), 0);
  }
  // The tilted plane really contained the three-quarter view: it was edge-on before turning.
  EXPECT_NEAR(elevation(threeQuarterView(), tiltedNormal), 0, 1e-9);
}

TEST(FramingView, FrameBoxFitsTheBoundingSphere) {
  Box box;
  box.extend({-1, -2, -3});
  box.extend({3, 2, 1});
  for (double aspect : {1.0, 0.5, 2.0}) {
    const CameraDesc c = frameBox(box, threeQuarterView(), aspect);
    const Vec3 toCentre = box.center() - c.eye;
    EXPECT_NEAR(length(cross(normalize(toCentre), c.dir)), 0, 1e-12);  // looking at the centre
    const double radius = 0.5 * length(box.size());
    const double fit = aspect < 1 ? std::atan(std::tan(c.halfAngle) * aspect) : c.halfAngle;
    EXPECT_NEAR(std::asin(radius / length(toCentre)), fit, 1e-12);
  }
}

}  // namespace
}  // namespace raygrid
