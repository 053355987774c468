// The .ray scene commands: shapes, groups, sub-scene instances and the animation commands read
// at rest. Part of RayFileParser (ray_file_parser.h).
#include <fmt/format.h>

#include <cmath>

#include "raygrid/io/nearest_word.h"
#include "raygrid/io/ray_file_parser.h"
#include "raygrid/io/tessellate.h"

namespace raygrid {
namespace {

Vec3 vec(const std::vector<double>& v, std::size_t i) { return {v[i], v[i + 1], v[i + 2]}; }

// The bottom row of a group matrix must be 0 0 0 1 for the transform to be affine.
bool isAffineRow(const Mat4& m) {
  return std::abs(m.m[3][0]) < 1e-9 && std::abs(m.m[3][1]) < 1e-9 && std::abs(m.m[3][2]) < 1e-9 &&
         std::abs(m.m[3][3] - 1) < 1e-9;
}

}  // namespace

void RayFileParser::onSphere(const RayCommand& cmd) {
  const auto& v = numbers(cmd);
  expectCount(cmd, 5, "m cx cy cz r");
  const int material = materialIndex(cmd, v[0]);
  const double r = v[4];
  if (r < 0) fail(keywordOf(cmd), fmt::format("negative radius {}", r));
  if (r == 0) return warn(keywordOf(cmd), "zero radius: sphere skipped");
  SphereDesc s;
  s.center = vec(v, 1);
  s.radius = r;
  s.material = material;
  m_geometry.spheres.push_back(m_groups.back().transform.apply(s));
}

void RayFileParser::onTriangle(const RayCommand& cmd) {
  const auto& v = numbers(cmd);
  expectCount(cmd, 4, "m i j k");
  TriangleDesc tri;
  tri.material = materialIndex(cmd, v[0]);
  bool anyUv = false;
  for (int k = 0; k < 3; ++k) {
    const int index = integer(arg(cmd, std::size_t(k) + 1), v[std::size_t(k) + 1], "a vertex index");
    if (index < 0 || std::size_t(index) >= m_vertices.size())
      fail(keywordOf(cmd), fmt::format("vertex index {} out of range ({} vertices defined)", index, m_vertices.size()));
    tri.v[k] = m_vertices[std::size_t(index)];
    anyUv = anyUv || tri.v[k].uv != Vec2{0, 0};
  }
  // A textured material reads the coordinates even when they are all zero; otherwise
  // coordinates count only when some are given.
  tri.hasUv = anyUv || (tri.material >= 0 && m_scene.materials[std::size_t(tri.material)].texture >= 0);
  m_geometry.triangles.push_back(m_groups.back().transform.apply(tri));
}

void RayFileParser::onBox(const RayCommand& cmd) {
  const auto& v = numbers(cmd);
  expectCount(cmd, 7, "m cx cy cz lx ly lz");
  const int material = materialIndex(cmd, v[0]);
  const Vec3 size = vec(v, 4);
  if (minComponent(size) < 0) fail(keywordOf(cmd), "negative side length");
  if (minComponent(size) == 0) return warn(keywordOf(cmd), "zero side length: box skipped");
  std::vector<TriangleDesc> local;
  tessellateBox(vec(v, 1), size, material, local);
  addTriangles(local);
}

void RayFileParser::onCylinder(const RayCommand& cmd) { onRoundSolid(cmd, false); }
void RayFileParser::onCone(const RayCommand& cmd) { onRoundSolid(cmd, true); }

void RayFileParser::onRoundSolid(const RayCommand& cmd, bool cone) {
  const auto& v = numbers(cmd);
  const RayToken& kw = keywordOf(cmd);
  RoundSolid solid;
  if (v.size() == 6) {
    // Axis along local y, h the full height.
    solid.center = vec(v, 1);
    solid.radius = v[4];
    solid.halfLength = 0.5 * v[5];
  } else if (v.size() == 9) {
    // Princeton 2008: an arbitrary axis, h the half length.
    solid.center = vec(v, 1);
    if (lengthSquared(vec(v, 4)) == 0) fail(kw, "the axis is zero");
    solid.axis = normalize(vec(v, 4));
    solid.radius = v[7];
    solid.halfLength = v[8];
  } else {
    failCount(cmd, "6 numbers (m cx cy cz r h) or 9 (m cx cy cz ax ay az r h)");
  }
  const int material = materialIndex(cmd, v[0]);
  if (solid.radius < 0) fail(kw, fmt::format("negative radius {}", solid.radius));
  if (solid.halfLength < 0) fail(kw, fmt::format("negative height {}", v.back()));
  if (solid.radius == 0 || solid.halfLength == 0)
    return warn(kw, fmt::format("zero radius or height: {} skipped", cone ? "cone" : "cylinder"));
  std::vector<TriangleDesc> local;
  if (cone)
    tessellateCone(solid, material, local);
  else
    tessellateCylinder(solid, material, local);
  addTriangles(local);
}

void RayFileParser::onPlane(const RayCommand& cmd) {
  const auto& v = numbers(cmd);
  expectCount(cmd, 7, "m px py pz nx ny nz");
  PlaneDesc plane;
  plane.material = materialIndex(cmd, v[0]);
  plane.point = vec(v, 1);
  if (lengthSquared(vec(v, 4)) == 0) fail(keywordOf(cmd), "the normal is zero");
  plane.normal = normalize(vec(v, 4));
  m_geometry.planes.push_back(m_groups.back().transform.apply(plane));
}

void RayFileParser::addTriangles(const std::vector<TriangleDesc>& local) {
  const ShapeTransform& transform = m_groups.back().transform;
  m_geometry.triangles.reserve(m_geometry.triangles.size() + local.size());
  for (const TriangleDesc& t : local) m_geometry.triangles.push_back(transform.apply(t));
}

void RayFileParser::onGroupBegin(const RayCommand& cmd) {
  const auto& v = numbers(cmd);
  const RayToken& kw = keywordOf(cmd);
  const bool last = m_commandIndex + 1 == m_lexer->commands().size();
  if (v.size() < 16 && last) {
    // A file cut short inside its final #group_begin (dog.ray): the group could hold nothing.
    return warn(kw, fmt::format("the file ends after {} of its 16 numbers; the empty group is ignored", v.size()));
  }
  expectCount(cmd, 16, "a 4x4 matrix, row by row");
  Mat4 m;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m.m[i][j] = v[std::size_t(4 * i + j)];
  if (!isAffineRow(m)) {
    warn(kw, "the bottom row is not 0 0 0 1; read as 0 0 0 1 (projective groups are not supported)");
    m.m[3] = {0, 0, 0, 1};
  }
  if (!m.inverse()) fail(kw, fmt::format("singular matrix (the determinant of its 3x3 part is {})", m.det3()));
  m_groups.push_back(Frame{m_groups.back().transform.then(m), kw.line});
}

void RayFileParser::onGroupEnd(const RayCommand& cmd) {
  if (cmd.argCount != 0) fail(arg(cmd, 0), fmt::format("expected no arguments, found '{}'", arg(cmd, 0).text));
  if (m_groups.size() <= 1) fail(keywordOf(cmd), "no open group to close");
  m_groups.pop_back();
}

void RayFileParser::onInstance(const RayCommand& cmd) {
  const auto& v = numbers(cmd);
  expectCount(cmd, 1, "k");
  const int k = integer(arg(cmd, 0), v[0], "the ray file index");
  if (k < 0 || std::size_t(k) >= m_rayFiles.size())
    fail(keywordOf(cmd), fmt::format("ray file index {} out of range ({} ray files defined)", k, m_rayFiles.size()));
  const RayGeometry& sub = m_rayFiles[std::size_t(k)];
  const ShapeTransform& transform = m_groups.back().transform;
  m_geometry.triangles.reserve(m_geometry.triangles.size() + sub.triangles.size());
  for (const TriangleDesc& t : sub.triangles) m_geometry.triangles.push_back(transform.apply(t));
  for (const SphereDesc& s : sub.spheres) m_geometry.spheres.push_back(transform.apply(s));
  for (const PlaneDesc& p : sub.planes) m_geometry.planes.push_back(transform.apply(p));
}

void RayFileParser::warnAnimation(const RayCommand& cmd) {
  if (m_state.warnedOnce.insert("animation:" + m_path).second)
    warn(keywordOf(cmd), "animation is not supported: joints are read as plain groups at rest, key files ignored");
}

void RayFileParser::onJointBegin(const RayCommand& cmd) {
  warnAnimation(cmd);
  // At rest a joint's parameters are zero, so it places its children as they are written.
  m_groups.push_back(Frame{m_groups.back().transform, keywordOf(cmd).line});
}

void RayFileParser::onAnimationIgnored(const RayCommand& cmd) { warnAnimation(cmd); }

void RayFileParser::onUnknown(const RayCommand& cmd) {
  const RayToken& kw = keywordOf(cmd);
  // A Rayshade file run through cpp starts with #include or #define and then its own words.
  for (std::size_t i = 0; i < cmd.argCount && i < 256; ++i)
    if (arg(cmd, i).text == "eyep" || arg(cmd, i).text == "lookp") {
      m_current = nullptr;  // the message is about the file, not the command
      fail(arg(cmd, i),
           fmt::format("this is a Rayshade scene ('{}' is a Rayshade keyword), not a .ray scene-graph file",
                       arg(cmd, i).text));
    }
  const std::string nearest = nearestWord(kw.text, knownCommands());
  const std::string suggestion = nearest.empty() ? std::string() : fmt::format("; did you mean {}?", nearest);
  if (!m_state.lenient)
    fail(kw, fmt::format("unknown command{} (--lenient skips unknown commands with a warning)", suggestion));
  if (m_state.warnedOnce.insert("unknown:" + std::string(kw.text)).second)
    warn(kw, fmt::format("unknown command, skipped with its {} argument{}{}", cmd.argCount,
                         cmd.argCount == 1 ? "" : "s", suggestion));
}

}  // namespace raygrid
