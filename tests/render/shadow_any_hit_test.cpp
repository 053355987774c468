// Shadow rays answered by any-hit walks: World::shadowOcclusion against every primitive tested
// one by one, and whole images against the nearest-hit walk they replace, byte for byte: the
// default scene, glass spheres, glass triangles, more glass than is tested one by one, textured
// glass, an opaque object inside a glass sphere; one and two threads, packets on and off.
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

// Every primitive tested: what lies on (0, tmax) decides the answer, an opaque surface first.
ShadowOcclusion bruteForce(const World& w, const Ray& r, double tmax) {
  bool any = false, opaque = false;
  auto seen = [&](int material) {
    any = true;
    opaque |= !w.materials()[std::size_t(material)].hasTransmission();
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
  return opaque ? ShadowOcclusion::Opaque : ShadowOcclusion::Transmissive;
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

namespace {

// A lit stage for glass: an opaque floor and back wall, a point light, a spot light, a
// directional light, a camera looking at the middle. Materials: 0 opaque, 1 glass, 2 glass with
// a texture, 3 a second opaque one.
SceneDesc glassStage() {
  SceneDesc s;
  s.materials.push_back(diffuseOnly({0.7, 0.7, 0.7}));
  MaterialDesc glass = glassMaterial();
  glass.diffuse = {0.03, 0.03, 0.03};
  glass.specular = {0.1, 0.1, 0.1};
  glass.ambient = {};
  s.materials.push_back(glass);
  MaterialDesc textured = glass;
  textured.texture = 0;
  s.materials.push_back(textured);
  s.materials.push_back(diffuseOnly({0.8, 0.3, 0.2}));
  std::vector<std::uint8_t> rgb;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x)
      for (int c = 0; c < 3; ++c) rgb.push_back(std::uint8_t((x + y) % 2 ? 255 : 40 + 60 * c));
  s.textures.push_back(TextureDesc{"checker", TextureImage::fromBytes(8, 8, std::move(rgb), 1.0 / 255.0)});
  s.planes.push_back(PlaneDesc{{0, -1, 0}, {0, 1, 0}, 0});
  addQuad(s, {-6, -1, -3}, {6, -1, -3}, {6, 5, -3}, {-6, 5, -3}, 3);
  s.lights.push_back(pointLight({2, 5, 4}, {0.8, 0.8, 0.8}));
  s.lights.back().radius = 0.4;
  LightDesc spot = pointLight({-2, 6, 2}, {0.5, 0.5, 0.4});
  spot.kind = LightKind::Spot;
  spot.direction = normalize(Vec3{0.3, -1, -0.3});
  spot.spotCutoff = 0.6;
  spot.spotDropoff = 3;
  s.lights.push_back(spot);
  LightDesc sun;
  sun.kind = LightKind::Directional;
  sun.direction = normalize(Vec3{-0.4, -1, -0.6});
  sun.diffuse = sun.specular = {0.2, 0.2, 0.25};
  s.lights.push_back(sun);
  s.camera = lookAt({0, 2.5, 8}, {0, 0.5, 0}, 0.45);
  s.hasCamera = true;
  return s;
}

void expectNearestHitBytes(const SceneDesc& desc) {
  const World world = World::build(desc);
  ASSERT_TRUE(world.anyTransmissive());
  auto render = [&](bool anyHit, bool packets, int threads) {
    RenderSettings s;
    s.width = 61;  // partial tiles and partial packets
    s.height = 45;
    s.spp = 2;
    s.seed = 5;
    s.threads = threads;
    s.packets = packets;
    s.anyHitShadows = anyHit;
    Renderer r(world, s);
    r.render(Camera(desc.camera, s.width, s.height));
    return RenderedFile{r.snapshot(), r.stats(), r.progress()};
  };
  const RenderedFile nearest = render(false, false, 1);
  const RenderedFile anyHit = render(true, false, 1);
  EXPECT_TRUE(sameBytes(nearest.image, anyHit.image));
  EXPECT_EQ(nearest.stats.rays[int(RayKind::Shadow)], anyHit.stats.rays[int(RayKind::Shadow)]);
  EXPECT_TRUE(sameBytes(nearest.image, render(true, true, 1).image));
  EXPECT_TRUE(sameBytes(nearest.image, render(true, false, 2).image));
  EXPECT_TRUE(sameBytes(nearest.image, render(true, true, 2).image));
  EXPECT_TRUE(sameBytes(nearest.image, render(false, true, 2).image));
}

// How many of a grid of floor points see a light through glass alone: every scene below must
// cast real glass shadows, or comparing with the nearest-hit walk would prove little.
int glassShadowedFloorPoints(const SceneDesc& desc) {
  const World w = World::build(desc);
  int through = 0;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      const Vec3 p{-4 + 0.2 * i, -1 + 1e-9, -3 + 0.175 * j};
      for (const LightDesc& l : desc.lights) {
        const bool directional = l.kind == LightKind::Directional;
        const Vec3 d = directional ? -l.direction : normalize(l.position - p);
        const double tmax = directional ? kInfinity : length(l.position - p);
        through += w.shadowOcclusion(Ray{p, d}, tmax) == ShadowOcclusion::Transmissive;
      }
    }
  return through;
}

}  // namespace

TEST(ShadowAnyHit, GlassSpheresHaveTheNearestHitWalksBytes) {
  SceneDesc s = glassStage();
  addSphere(s, {-1.2, 0.3, 0}, 1.0, 1);
  addSphere(s, {1.4, 0, 0.8}, 0.8, 1);
  addSphere(s, {0.2, -0.4, 1.8}, 0.5, 3);
  EXPECT_GT(glassShadowedFloorPoints(s), 100);
  expectNearestHitBytes(s);
}

TEST(ShadowAnyHit, GlassTrianglesHaveTheNearestHitWalksBytes) {
  SceneDesc s = glassStage();
  addBox(s, {-2, -0.5, -1}, {-0.5, 1.2, 0.5}, 1);  // 12 glass triangles: their own grid
  addBox(s, {0.5, -1, 0}, {1.5, 0.5, 1}, 3);
  EXPECT_GT(glassShadowedFloorPoints(s), 100);
  expectNearestHitBytes(s);
}

TEST(ShadowAnyHit, FewGlassTrianglesHaveTheNearestHitWalksBytes) {
  SceneDesc s = glassStage();
  addQuad(s, {-2, 1.5, -1}, {1, 1.5, -1}, {1, 1.5, 2}, {-2, 1.5, 2}, 1);  // a glass roof: two triangles
  addSphere(s, {0, 0, 0}, 0.7, 3);
  EXPECT_GT(glassShadowedFloorPoints(s), 100);
  expectNearestHitBytes(s);
}

TEST(ShadowAnyHit, MoreGlassThanTestedOneByOneHasTheNearestHitWalksBytes) {
  SceneDesc s = glassStage();
  Uniform rng(17);
  for (int i = 0; i < 24; ++i)
    addSphere(s, {rng.uniform() * 6 - 3, rng.uniform() * 3 - 0.8, rng.uniform() * 4 - 2}, 0.2 + 0.3 * rng.uniform(),
              i % 4 == 3 ? 3 : 1);
  s.planes.push_back(PlaneDesc{{0, 3.5, 0}, {0, -1, 0}, 1});  // a glass ceiling
  EXPECT_GT(glassShadowedFloorPoints(s), 100);
  expectNearestHitBytes(s);
}

TEST(ShadowAnyHit, TexturedGlassHasTheNearestHitWalksBytes) {
  SceneDesc s = glassStage();
  addBox(s, {-2, -0.5, -1}, {0, 1.5, 1}, 2);
  addSphere(s, {1.3, 0.2, 0.5}, 0.9, 2);
  EXPECT_GT(glassShadowedFloorPoints(s), 100);
  expectNearestHitBytes(s);
}

TEST(ShadowAnyHit, OpaqueObjectInsideGlassHasTheNearestHitWalksBytes) {
  SceneDesc s = glassStage();
  addSphere(s, {0, 0.8, 0}, 1.8, 1);
  addSphere(s, {0.4, 0.8, 0.3}, 0.6, 3);
  addBox(s, {-1.2, 0.3, -0.4}, {-0.5, 1.0, 0.3}, 0);
  EXPECT_GT(glassShadowedFloorPoints(s), 100);
  expectNearestHitBytes(s);
}

TEST(ShadowAnyHit, NestedAndOverlappingGlassSpheresHaveTheNearestHitWalksBytes) {
  // Round glass only, a few spheres: packets walk the crossings in lanes (World::roundGlass).
  // A sphere inside another, two that overlap, one the spot and the sun see through twice, in
  // glass of different colours: shadow rays cross up to six surfaces, nearest first, and one
  // more lies beyond a light.
  SceneDesc s = glassStage();
  MaterialDesc tinted = s.materials[1];
  tinted.transmission = {0.9, 0.6, 0.3};
  s.materials.push_back(tinted);  // 4
  addSphere(s, {-1.0, 0.6, 0}, 1.4, 1);
  addSphere(s, {-1.0, 0.6, 0}, 0.6, 4);  // inside the first
  addSphere(s, {1.3, 0.4, 0.6}, 0.9, 4);
  addSphere(s, {1.9, 0.8, 0.9}, 0.7, 1);  // through the one before
  addSphere(s, {0.3, 2.6, 1.2}, 0.5, 4);  // above the others, under the lights
  // Past the sphere light, on the line from the spheres below: the walk must stop at the light.
  addSphere(s, {2.12, 5.8, 4.59}, 0.5, 1);
  EXPECT_EQ(World::build(s).roundGlass().size(), 6u);
  EXPECT_GT(glassShadowedFloorPoints(s), 100);
  expectNearestHitBytes(s);
}
