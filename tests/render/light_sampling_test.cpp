// Light sampling without libm's trigonometry: the quarter-turn sine and cosine against libm, and
// the horizon test that lets a light with no sample above a surface go without a shadow ray.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "raygrid/math/random.h"
#include "raygrid/math/sampling.h"
#include "raygrid/render/light_sample.h"

using namespace raygrid;

TEST(SinCos2Pi, AgreesWithLibmToAFewUlps) {
  RandomStream rng{12345};
  for (std::uint32_t i = 0; i < 200000; ++i) {
    const double u = i < 4096 ? i / 4096.0 : rng.uniform(i);
    const Vec2 got = sinCos2Pi(u);
    const double phi = 2 * std::numbers::pi * u;
    EXPECT_NEAR(got.x, std::cos(phi), 1e-15) << u;
    EXPECT_NEAR(got.y, std::sin(phi), 1e-15) << u;
  }
}

TEST(SinCos2Pi, QuarterTurnsAreExact) {
  EXPECT_EQ(sinCos2Pi(0.0), (Vec2{1, 0}));
  EXPECT_EQ(sinCos2Pi(0.25), (Vec2{-0.0, 1}));
  EXPECT_EQ(sinCos2Pi(0.5), (Vec2{-1, -0.0}));
  EXPECT_EQ(sinCos2Pi(0.75), (Vec2{0, -1}));
}

namespace {

// The largest n·l over many samples of the light seen from p.
double highestSample(const PreparedLight& light, const LightView& view, const Vec3& n) {
  double highest = -2;
  RandomStream rng{7};
  for (std::uint32_t i = 0; i < 4096; ++i) {
    const Vec2 u = stratified2D(i, 4096, rng.uniform(2 * i), rng.uniform(2 * i + 1));
    highest = std::max(highest, dot(n, sampleLight(light, view, u).dir));
  }
  return highest;
}

}  // namespace

TEST(LightView, BelowOnlyWhenNoSampleRisesAboveTheHorizon) {
  LightDesc desc;
  desc.position = {0, 10, 0};
  const PreparedLight sphere = PreparedLight::make(desc, 2.0);
  const Vec3 p{0, 0, 0};
  const LightView view = viewLight(sphere, p);
  ASSERT_TRUE(view.valid);
  ASSERT_NEAR(view.sinAlpha, 0.2, 1e-15);
  // Normals tilted from the light by angles around 90° + α, where the cone meets the horizon.
  const double alpha = std::asin(view.sinAlpha);
  for (double extra : {-0.05, -1e-3, 1e-3, 0.05, 0.5}) {
    const double tilt = std::numbers::pi / 2 + alpha + extra;
    const Vec3 n{std::sin(tilt), std::cos(tilt), 0};
    const double highest = highestSample(sphere, view, n);
    if (view.below(n))
      EXPECT_LE(highest, 0) << "tilt " << extra;
    else
      EXPECT_GT(highest, -1e-3) << "tilt " << extra << ": a light below the horizon kept";
  }
  // A point light: below exactly when its one direction is.
  const PreparedLight point = PreparedLight::make(desc, 0.0);
  const LightView pv = viewLight(point, p);
  EXPECT_EQ(pv.sinAlpha, 0);
  EXPECT_TRUE(pv.below({0, -1, 0}));
  EXPECT_TRUE(pv.below({1, 0, 0}));
  EXPECT_FALSE(pv.below(normalize(Vec3{1, 1e-6, 0})));
}

TEST(LightView, SpotOutsideItsConeIsNotValid) {
  LightDesc desc;
  desc.kind = LightKind::Spot;
  desc.position = {0, 10, 0};
  desc.direction = {0, -2, 0};  // not unit: the prepared axis is
  desc.spotCutoff = 0.3;
  const PreparedLight spot = PreparedLight::make(desc, 0.5);
  EXPECT_TRUE(viewLight(spot, {0, 0, 0}).valid);
  EXPECT_TRUE(viewLight(spot, {std::tan(0.29) * 10, 0, 0}).valid);
  EXPECT_FALSE(viewLight(spot, {std::tan(0.31) * 10, 0, 0}).valid);
}
