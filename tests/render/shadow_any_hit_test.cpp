// Shadow rays answered by any-hit walks: World::shadowOcclusion against every primitive tested
// one by one, and whole images against the nearest-hit walk they replace, byte for byte.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "raygrid/accel/world.h"
#include "raygrid/render/renderer.h"
#include "scene_builders.h"

using namespace raygrid;
using namespace raygrid::test;

namespace {

struct Uniform {
  std::mt19937_64 engine;
  explicit Uniform(unsigned seed) : engine(seed) {}
  double uniform() { return std::uniform_real_distribution<double>(0, 1)(engine); }
};

MaterialDesc glassMaterial() {
  MaterialDesc m;
  m.transmission = {0.8, 0.9, 0.7};
  m.ior = 1.5;
  return m;
}

// Opaque and transmissive triangles, spheres and planes mixed: material 0 opaque, 1 glass.
SceneDesc mixedScene() {
  SceneDesc s;
  s.materials.push_back(diffuseOnly({0.7, 0.7, 0.7}));
  s.materials.push_back(glassMaterial());
  Uniform rng(7);
  for (int i = 0; i < 60; ++i) {
    SphereDesc sp;
    sp.center = {rng.uniform() * 8 - 4, rng.uniform() * 8 - 4, rng.uniform() * 8 - 4};
    sp.radius = 0.2 + 0.4 * rng.uniform();
    sp.material = i % 3 == 0 ? 1 : 0;
    s.spheres.push_back(sp);
  }
  for (int i = 0; i < 200; ++i) {
    TriangleDesc t;
    const Vec3 c{rng.uniform() * 8 - 4, rng.uniform() * 8 - 4, rng.uniform() * 8 - 4};
    for (auto& v : t.v) v.position = c + Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
    t.material = i % 4 == 0 ? 1 : 0;
    s.triangles.push_back(t);
  }
  s.planes.push_back(PlaneDesc{{0, -5, 0}, {0, 1, 0}, 0});
  s.planes.push_back(PlaneDesc{{0, 0, -6}, {0, 0, 1}, 1});
  return s;
}

// Every primitive tested: what lies on (0, tmax) decides the answer.
ShadowOcclusion bruteForce(const World& w, const Ray& r, double tmax) {
  bool any = false, transmissive = false;
  auto seen = [&](int material) {
    any = true;
    transmissive |= w.materials()[std::size_t(material)].hasTransmission();
  };
  const SceneDesc s = mixedScene();
  double t, u, v;
  for (std::size_t i = 0; i < w.triangles().size(); ++i)
    if (intersectTriangle(w.triangles()[i], r, 0, tmax, t, u, v)) seen(s.triangles[i].material);
  for (std::size_t i = 0; i < w.spheres().size(); ++i)
    if (intersectSphere(w.spheres()[i], r, 0, tmax, t)) seen(s.spheres[i].material);
  for (std::size_t i = 0; i < w.planes().size(); ++i)
    if (intersectPlane(w.planes()[i], r, 0, tmax, t)) seen(s.planes[i].material);
  if (!any) return ShadowOcclusion::Clear;
  return transmissive ? ShadowOcclusion::Transmissive : ShadowOcclusion::Opaque;
}

RenderedFile renderDefault(bool anyHit, int threads) {
  RenderSettings s;
  s.width = 80;
  s.height = 60;
  s.spp = 4;
  s.seed = 3;
  s.threads = threads;
  s.anyHitShadows = anyHit;
  return renderFile(defaultScenePath(), s);
}

}  // namespace

TEST(ShadowAnyHit, OcclusionClassMatchesEveryPrimitiveTested) {
  const World w = World::build(mixedScene());
  Uniform rng(11);
  int counts[3] = {};
  for (int i = 0; i < 20000; ++i) {
    const Vec3 o{rng.uniform() * 10 - 5, rng.uniform() * 10 - 5, rng.uniform() * 10 - 5};
    const Vec3 d = normalize(Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5));
    const double tmax = i % 5 == 0 ? kInfinity : 0.5 + 6 * rng.uniform();
    const Ray r{o, d};
    const ShadowOcclusion expected = bruteForce(w, r, tmax);
    ASSERT_EQ(int(w.shadowOcclusion(r, tmax)), int(expected)) << "ray " << i;
    ++counts[int(expected)];
  }
  // All three answers really occur, so each branch was checked.
  EXPECT_GT(counts[int(ShadowOcclusion::Clear)], 500);
  EXPECT_GT(counts[int(ShadowOcclusion::Opaque)], 500);
  EXPECT_GT(counts[int(ShadowOcclusion::Transmissive)], 500);
}

TEST(ShadowAnyHit, DefaultSceneHasTheNearestHitWalksBytes) {
  // The scene holds glass in front of its lights: shadow rays of all three kinds occur.
  const RenderedFile nearest = renderDefault(false, 1);
  const RenderedFile anyHit = renderDefault(true, 1);
  EXPECT_TRUE(sameBytes(nearest.image, anyHit.image));
  EXPECT_EQ(nearest.stats.rays[int(RayKind::Shadow)], anyHit.stats.rays[int(RayKind::Shadow)]);
  EXPECT_TRUE(sameBytes(anyHit.image, renderDefault(true, 2).image));
}
