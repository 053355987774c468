// Pinhole or thin-lens camera with square pixels: pixel (x, y) from the top-left, x right, y down.
// Centre ray: normalize(D + (2(x+0.5)/W − 1)·tanθ·(W/H)·R + (1 − 2(y+0.5)/H)·tanθ·U).
#pragma once

#include <cmath>
#include <optional>

#include "raygrid/math/box.h"
#include "raygrid/math/random.h"
#include "raygrid/math/ray.h"
#include "raygrid/math/sampling.h"
#include "raygrid/scene/framing_view.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

class Camera {
 public:
  Camera() = default;
  Camera(const CameraDesc& desc, int width, int height);

  // Ray through the continuous image point (fx, fy) in pixels: (x + 0.5, y + 0.5) is the
  // centre of pixel (x, y). Direction is unit length.
  // From steps per pixel computed once: the corner direction plus fx and fy steps right and down.
  Ray ray(double fx, double fy) const {
    const Vec3 d = m_corner + m_stepX * fx + m_stepY * fy;
    return Ray{m_desc.eye, d * (1.0 / std::sqrt(dot(d, d)))};
  }
  Ray pixelCentreRay(int x, int y) const { return ray(x + 0.5, y + 0.5); }
  // ray(fx[k], fy[k]) for k in [0, count), count <= 16: in AVX-512 lanes where the processor has
  // them (render/camera_lanes.h), the same bits.
  void rays(const double* fx, const double* fy, int count, Ray* out) const;
  // The same through the lens point that lens, uniform in [0, 1)², picks (concentric map onto
  // the disk): every ray through (fx, fy) meets the pinhole ray on the plane of focus.
  Ray ray(double fx, double fy, Vec2 lens) const;
  bool hasLens() const { return m_desc.lensRadius > 0; }

  const CameraDesc& desc() const { return m_desc; }
  int width() const { return m_width; }
  int height() const { return m_height; }
  Vec3 right() const { return m_r; }
  Vec3 up() const { return m_u; }
  Vec3 forward() const { return m_d; }

 private:
  CameraDesc m_desc;
  int m_width = 1, m_height = 1;
  Vec3 m_d{0, 0, -1}, m_r{1, 0, 0}, m_u{0, 1, 0};
  double m_tanX = 1, m_tanY = 1;
  // Direction through image point (0, 0), and its change per pixel along x and along y.
  Vec3 m_corner{-1, 1, -1}, m_stepX{2, 0, 0}, m_stepY{0, -2, 0};
};

// The lens point of an eye sample, in [0, 1)²: the sample's stratum of the pixel's spp, in an
// order of its own (so that lens and pixel strata are not paired alike in every pixel), jittered
// by a stream derived from the eye ray's. A pure function of its arguments, like every random
// choice of the renderer, so images do not depend on the thread count.
Vec2 lensSample(const RandomStream& eye, std::uint32_t sample, std::uint32_t spp, std::uint64_t pixelKey);

// What sizes a filtered texture lookup, after pbrt-v4's Camera::Approximate_dp_dxy: wherever a
// ray hits, the footprint is that of a pixel seen from the eye, |p - eye| · radiansPerPixel
// wide across the line of sight, shrunk by max(1/8, 1/sqrt(spp)) since the samples of a pixel
// average the texture too.
struct PixelFootprint {
  Vec3 eye;
  double radiansPerPixel = 0;  // 0: no footprint (plain bilinear lookups)
};
PixelFootprint pixelFootprint(const Camera& camera, int spp);

// Replacements for parts of a scene's camera (the command line's --look-from and the rest);
// what is not set keeps the scene's.
struct CameraOverrides {
  std::optional<Vec3> lookFrom, lookAt, up;
  std::optional<double> fovDegrees;     // the full vertical field of view
  std::optional<double> lensRadius;     // the aperture: radius of the lens, scene units
  std::optional<double> focusDistance;  // along the view direction
  bool any() const { return lookFrom || lookAt || up || fovDegrees || lensRadius || focusDistance; }
};

// camera with overrides applied. Looking at a point turns the camera towards it; a lens without
// a focus distance focuses on the look-at point, else on the centre of sceneBounds. Throws
// std::invalid_argument for a look-at point at the eye, an up vector along the view, a field of
// view outside (0, 180) degrees or a negative aperture or focus distance.
CameraDesc applyCameraOverrides(CameraDesc camera, const CameraOverrides& overrides, const Box& sceneBounds);

// view (its direction, up and angle) moved back from box's centre until the box's bounding
// sphere fits the narrower of the two fields of view of an image width/height = aspect.
CameraDesc frameBox(const Box& box, const CameraDesc& view = threeQuarterView(), double aspect = 1.0);

// The scene's own camera, or the framing camera of a scene without one: framingView(scene)
// fitted to bounds (the world's, planes left out).
CameraDesc sceneCamera(const SceneDesc& scene, const Box& bounds, double aspect = 1.0);

}  // namespace raygrid
