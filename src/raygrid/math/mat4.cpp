#include "raygrid/math/mat4.h"

#include <cmath>

namespace raygrid {

Mat4 Mat4::translate(const Vec3& t) {
  Mat4 r;
  r.m[0][3] = t.x;
  r.m[1][3] = t.y;
  r.m[2][3] = t.z;
  return r;
}

Mat4 Mat4::scale(const Vec3& s) {
  Mat4 r;
  r.m[0][0] = s.x;
  r.m[1][1] = s.y;
  r.m[2][2] = s.z;
  return r;
}

Mat4 Mat4::operator*(const Mat4& o) const {
  Mat4 r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += m[i][k] * o.m[k][j];
      r.m[i][j] = s;
    }
  return r;
}

Vec3 Mat4::point(const Vec3& p) const {
  return {m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3],
          m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3],
          m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3]};
}

Vec3 Mat4::vector(const Vec3& v) const {
  return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
          m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

Vec3 Mat4::normal(const Vec3& n) const {
  // The cofactor matrix is det * inverse transpose; its sign and scale vanish on normalizing,
  // except that a negative determinant (mirroring) flips orientation, which we keep.
  const auto& a = m;
  const Vec3 c0{a[1][1] * a[2][2] - a[1][2] * a[2][1], a[1][2] * a[2][0] - a[1][0] * a[2][2],
                a[1][0] * a[2][1] - a[1][1] * a[2][0]};
  const Vec3 c1{a[0][2] * a[2][1] - a[0][1] * a[2][2], a[0][0] * a[2][2] - a[0][2] * a[2][0],
                a[0][1] * a[2][0] - a[0][0] * a[2][1]};
  const Vec3 c2{a[0][1] * a[1][2] - a[0][2] * a[1][1], a[0][2] * a[1][0] - a[0][0] * a[1][2],
                a[0][0] * a[1][1] - a[0][1] * a[1][0]};
  Vec3 r = c0 * n.x + c1 * n.y + c2 * n.z;
  if (det3() < 0) r = -r;
  return normalize(r);
}

double Mat4::det3() const {
  const auto& a = m;
  return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
         a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
}

Mat4 Mat4::transpose() const {
  Mat4 r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r.m[i][j] = m[j][i];
  return r;
}

std::optional<Mat4> Mat4::inverse() const {
  const double d = det3();
  double scale = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) scale = std::max(scale, std::abs(m[i][j]));
  if (!std::isfinite(d) || scale == 0 || std::abs(d) <= 1e-12 * scale * scale * scale) return std::nullopt;
  const auto& a = m;
  Mat4 r;
  const double id = 1.0 / d;
  r.m[0][0] = (a[1][1] * a[2][2] - a[1][2] * a[2][1]) * id;
  r.m[0][1] = (a[0][2] * a[2][1] - a[0][1] * a[2][2]) * id;
  r.m[0][2] = (a[0][1] * a[1][2] - a[0][2] * a[1][1]) * id;
  r.m[1][0] = (a[1][2] * a[2][0] - a[1][0] * a[2][2]) * id;
  r.m[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) * id;
  r.m[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) * id;
  r.m[2][0] = (a[1][0] * a[2][1] - a[1][1] * a[2][0]) * id;
  r.m[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) * id;
  r.m[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) * id;
  for (int i = 0; i < 3; ++i) r.m[i][3] = -(r.m[i][0] * a[0][3] + r.m[i][1] * a[1][3] + r.m[i][2] * a[2][3]);
  r.m[3] = {0, 0, 0, 1};
  return r;
}

}  // namespace raygrid
