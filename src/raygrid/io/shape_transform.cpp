#include "raygrid/io/shape_transform.h"

#include <cmath>

namespace raygrid {
namespace {

bool isIdentityMatrix(const Mat4& m) {
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (m.m[i][j] != (i == j ? 1.0 : 0.0)) return false;
  return true;
}

VertexDesc placeVertex(const Mat4& m, const VertexDesc& v) {
  VertexDesc out = v;
  out.position = m.point(v.position);
  // A zero normal means "use the face normal" and must stay zero.
  if (v.normal != Vec3{0, 0, 0}) out.normal = m.normal(v.normal);
  return out;
}

}  // namespace

bool isSimilarity(const double a[3][3], double& scale) {
  double g[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) g[i][j] = a[0][i] * a[0][j] + a[1][i] * a[1][j] + a[2][i] * a[2][j];
  const double s2 = (g[0][0] + g[1][1] + g[2][2]) / 3.0;
  if (!(s2 > 0) || !std::isfinite(s2)) return false;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (std::abs(g[i][j] - (i == j ? s2 : 0.0)) > kSimilarityTolerance * s2) return false;
  scale = std::sqrt(s2);
  return true;
}

ShapeTransform::ShapeTransform(const Mat4& m) : m_matrix(m), m_identity(isIdentityMatrix(m)) {}

TriangleDesc ShapeTransform::apply(const TriangleDesc& t) const {
  if (m_identity) return t;
  TriangleDesc out = t;
  for (int k = 0; k < 3; ++k) out.v[k] = placeVertex(m_matrix, t.v[k]);
  return out;
}

SphereDesc ShapeTransform::apply(const SphereDesc& s) const {
  if (m_identity) return s;
  SphereDesc out = s;
  out.center = m_matrix.point(s.center);
  // combined = L · (the sphere's own map); for a plain sphere its own map is the identity.
  double combined[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double sum = 0;
      for (int k = 0; k < 3; ++k) sum += m_matrix.m[i][k] * (s.ellipsoid ? s.linear[k][j] : (k == j ? 1.0 : 0.0));
      combined[i][j] = sum;
    }
  double scale = 1;
  if (isSimilarity(combined, scale)) {
    out.ellipsoid = false;
    out.radius = s.radius * scale;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out.linear[i][j] = i == j ? 1.0 : 0.0;
  } else {
    out.ellipsoid = true;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out.linear[i][j] = combined[i][j];
  }
  return out;
}

PlaneDesc ShapeTransform::apply(const PlaneDesc& p) const {
  if (m_identity) return p;
  PlaneDesc out = p;
  out.point = m_matrix.point(p.point);
  out.normal = m_matrix.normal(p.normal);
  return out;
}

LightDesc ShapeTransform::apply(const LightDesc& l) const {
  if (m_identity) return l;
  LightDesc out = l;
  out.position = m_matrix.point(l.position);
  out.direction = normalize(m_matrix.vector(l.direction));
  // A spherical light keeps its volume's scale; a non-uniform group cannot squash it.
  out.radius = l.radius * std::cbrt(std::abs(m_matrix.det3()));
  return out;
}

}  // namespace raygrid
