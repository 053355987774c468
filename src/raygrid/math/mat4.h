// 4x4 affine matrix multiplying column vectors, as the .ray #group_begin writes it (row by row).
// Used only at load time to place shapes; the render path sees world-space data.
#pragma once

#include <array>
#include <optional>

#include "raygrid/math/vec3.h"

namespace raygrid {

struct Mat4 {
  std::array<std::array<double, 4>, 4> m{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};

  static Mat4 identity() { return {}; }
  static Mat4 translate(const Vec3& t);
  static Mat4 scale(const Vec3& s);

  Mat4 operator*(const Mat4& o) const;
  Vec3 point(const Vec3& p) const;   // affine transform of a point
  Vec3 vector(const Vec3& v) const;  // linear part only
  Vec3 normal(const Vec3& n) const;  // inverse transpose of the linear part, renormalized
  double det3() const;               // determinant of the upper-left 3x3
  // Inverse of an affine matrix; nullopt when the linear part is singular (|det| tiny
  // relative to the scale of the matrix).
  std::optional<Mat4> inverse() const;
  Mat4 transpose() const;
};

}  // namespace raygrid
