// Everything that controls a render besides the scene and the camera.
// Defaults: 16 jittered samples per pixel, Gaussian weights, depth 5.
#pragma once

#include <cstdint>

namespace raygrid {

// What a render writes: the shaded colour, or one of the outputs of render/aov.h.
enum class Aov : std::uint8_t { Color, Depth, Cells, Tests, Normal, Albedo, Prim };

// The most samples per pixel a render or the viewer's ] key may ask for.
constexpr int kMaxSpp = 1 << 20;

// How textures are looked up: bilinear in the image as stored, or trilinear in its mip map over
// the pixel's footprint (shader.cpp, docs/rendering.md "Textures").
enum class TextureFilter : std::uint8_t { Bilinear, Trilinear };

// Which lights a hit sends shadow rays to: every light that can light it, or one of them,
// picked by its unshadowed contribution there and weighted by the inverse of its chance
// (fewer rays a sample, more noise in each, the same image on average: docs/rendering.md).
enum class LightSampling : std::uint8_t { All, One };

struct RenderSettings {
  int width = 512, height = 512;
  int spp = 16;  // samples per pixel
  std::uint64_t seed = 0;
  int maxDepth = 5;            // eye ray is depth 0; reflection/refraction children depth + 1
  double minWeight = 1e-4;     // a ray carrying less (max channel) is dropped
  int threads = 0;             // 0 = every core
  double filterRadius = 1.0;   // samples are jittered within this many pixels of the centre
  double filterSigma = 0.5;    // Gaussian standard deviation in pixels
  double lightRadius = -1;     // >= 0 overrides every point/spot light's radius
  double gloss = -1;           // >= 0 overrides every reflective material's gloss
  bool softShadows = true;     // false: light radius treated as 0 (viewer's L)
  bool glossy = true;          // false: gloss treated as 0 (viewer's O)
  int shadowRaysPerLight = 1;  // per eye sample and hit
  int glossyRaysPerHit = 1;    // per eye sample and reflective hit
  LightSampling lightSampling = LightSampling::All;
  Aov aov = Aov::Color;
  // false: every shadow ray of a scene with transmissive materials walks its hits nearest first
  // (the reference the any-hit answers are tested against; the image is the same).
  bool anyHitShadows = true;
  // The viewer's: before the full-resolution passes, coarse ones of one ray per 8×8, then 4×4
  // and 2×2 pixels, each shown enlarged where the film has no sample yet (colour only).
  bool previewPasses = false;
  // The ray trees of 4×4 neighbouring pixels traced level by level in packets of up to 16
  // (World::intersect16, shadow rays per light): the same image as one ray at a time.
  // The command line's default (`--packets auto`) is on where the frustum kernel runs
  // (Grid::frustumPackets: AVX-512), where packets pay (docs/performance.md, "Real time").
  bool packets = false;
  // Every light's shadow rays from a hit computed eight lights at a time where the processor has
  // AVX-512 (render/light_lanes.h); false: one at a time. The same image either way.
  bool lightLanes = true;
  TextureFilter textureFilter = TextureFilter::Bilinear;  // as the stored reference images were made
};

}  // namespace raygrid
