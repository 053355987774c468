// Warps from the unit square to disks, spheres, cones and hemispheres, plus stratification.
// All take uniform numbers in [0,1) so that callers control the random stream.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

#include "raygrid/math/sin_cos_series.h"
#include "raygrid/math/vec3.h"

namespace raygrid {

// Orthonormal frame around a unit vector n (Duff et al. 2017, "Building an orthonormal basis, revisited").
struct Frame {
  Vec3 s, t, n;
  static Frame fromZ(const Vec3& n) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double b = n.x * n.y * a;
    return {Vec3{1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x}, Vec3{b, sign + n.y * n.y * a, -n.y}, n};
  }
  Vec3 toWorld(const Vec3& v) const { return s * v.x + t * v.y + n * v.z; }
};

// Concentric map (Shirley & Chiu) of [0,1)^2 onto the unit disk; keeps strata compact.
inline Vec2 sampleDiskConcentric(double u1, double u2) {
  const double a = 2 * u1 - 1, b = 2 * u2 - 1;
  if (a == 0 && b == 0) return {0, 0};
  double r, phi;
  if (std::abs(a) > std::abs(b)) {
    r = a;
    phi = (std::numbers::pi / 4) * (b / a);
  } else {
    r = b;
    phi = (std::numbers::pi / 2) - (std::numbers::pi / 4) * (a / b);
  }
  return {r * std::cos(phi), r * std::sin(phi)};
}

// Uniform direction on the unit sphere.
inline Vec3 sampleSphereUniform(double u1, double u2) {
  const double z = 1 - 2 * u1;
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  const double phi = 2 * std::numbers::pi * u2;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// (cos 2πu, sin 2πu) for u in [0, 1) without a libm call: the quarter turn nearest u is taken
// exactly (u − q/4 is exact by Sterbenz), the rest, within ±π/4, by its Taylor series to the 16th
// power (truncation below 5·10⁻¹⁷). Within 8·10⁻¹⁶ of libm's cos and sin of 2π·u, whose own
// argument 2π·u is rounded first (an error of up to 9·10⁻¹⁶).
inline Vec2 sinCos2Pi(double u) {
  const int q = int(u * 4 + 0.5);
  const double x = (u - 0.25 * q) * (2 * std::numbers::pi), x2 = x * x;
  double s = 0, c = 0;
  for (const double k : kSinSeries) s = s * x2 + k;
  for (const double k : kCosSeries) c = c * x2 + k;
  s *= x;
  switch (q & 3) {
    case 0:
      return {c, s};
    case 1:
      return {-s, c};
    case 2:
      return {-c, -s};
    default:
      return {s, -c};
  }
}

// Uniform direction in the cone of half-angle with cosine cosMax around +z.
inline Vec3 sampleConeUniform(double u1, double u2, double cosMax) {
  const double cosT = (1 - u1) + u1 * cosMax;
  const double sinT = std::sqrt(std::max(0.0, 1 - cosT * cosT));
  const Vec2 cs = sinCos2Pi(u2);
  return {sinT * cs.x, sinT * cs.y, cosT};
}

// Cosine-weighted direction on the hemisphere around +z.
inline Vec3 sampleCosineHemisphere(double u1, double u2) {
  const Vec2 d = sampleDiskConcentric(u1, u2);
  return {d.x, d.y, std::sqrt(std::max(0.0, 1 - d.x * d.x - d.y * d.y))};
}

// Stratum (sx, sy) of sample index i among n samples laid out as a near-square grid,
// jittered by (u1, u2): gives a point in [0,1)^2. Samples of one pixel cover the square evenly.
inline Vec2 stratified2D(std::uint32_t i, std::uint32_t n, double u1, double u2) {
  if (n <= 1) return {u1, u2};
  std::uint32_t nx = std::uint32_t(std::sqrt(double(n)));
  while (n % nx != 0) --nx;  // nx * ny == n exactly, so every stratum is used once
  const std::uint32_t ny = n / nx;
  const std::uint32_t sx = i % nx, sy = (i / nx) % ny;
  return {(sx + u1) / nx, (sy + u2) / ny};
}

}  // namespace raygrid

namespace raygrid {

// A pseudo-random permutation of [0, n) keyed by `key` (cycle-walking a bijection on the next
// power of two). Gives each pixel its own order of strata, so that the first samples of a
// progressive render are spread over the pixel instead of sitting in one corner.
inline std::uint32_t permuteIndex(std::uint32_t i, std::uint32_t n, std::uint64_t key) {
  if (n <= 1) return 0;
  std::uint32_t bits = 1;
  while ((1u << bits) < n) ++bits;
  const std::uint32_t mask = (1u << bits) - 1;
  const std::uint32_t k1 = std::uint32_t(key) | 1u, k2 = std::uint32_t(key >> 32);
  std::uint32_t x = i;
  do {
    x = (x * (k1 * 2 + 1)) & mask;  // odd multiplier: bijective mod 2^bits
    x = (x + k2) & mask;
    x ^= x >> ((bits + 1) / 2);    // xorshift right: bijective
    x = (x * 0x2C1B3C6Du) & mask;  // 0x2C1B3C6D is odd
    x ^= x >> ((bits + 1) / 2);
  } while (x >= n);
  return x;
}

}  // namespace raygrid
