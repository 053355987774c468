// Places .ray shapes and lights under the current group matrix: positions by the matrix,
// normals by its inverse transpose, spheres as ellipsoids when the matrix is no similarity.
#pragma once

#include "raygrid/math/mat4.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

// An affine object-to-world matrix with the facts the readers ask of it computed once: whether
// it is the identity (the common case, skipped), and whether it keeps spheres round.
class ShapeTransform {
 public:
  ShapeTransform() = default;
  explicit ShapeTransform(const Mat4& m);

  const Mat4& matrix() const { return m_matrix; }
  bool isIdentity() const { return m_identity; }
  // outer.then(inner): the transform of a group nested inside this one (world = outer · inner).
  ShapeTransform then(const Mat4& inner) const { return ShapeTransform(m_matrix * inner); }

  TriangleDesc apply(const TriangleDesc& t) const;
  // A sphere stays a sphere (radius scaled) while the combined linear map is a rotation times a
  // uniform scale; otherwise it becomes an ellipsoid that keeps its radius and gains the map.
  SphereDesc apply(const SphereDesc& s) const;
  PlaneDesc apply(const PlaneDesc& p) const;
  LightDesc apply(const LightDesc& l) const;

 private:
  Mat4 m_matrix;
  bool m_identity = true;
};

// Relative tolerance under which AᵀA counts as a multiple of the identity. Matrices in real
// files carry six decimals, so an exact test would turn every rotated sphere into an ellipsoid.
inline constexpr double kSimilarityTolerance = 1e-5;

// Whether the 3×3 map a is a rotation (or reflection) times a uniform scale; sets scale if so.
bool isSimilarity(const double a[3][3], double& scale);

}  // namespace raygrid
