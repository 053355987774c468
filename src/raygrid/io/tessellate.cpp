#include "raygrid/io/tessellate.h"

#include <cmath>
#include <numbers>

namespace raygrid {
namespace {

VertexDesc vertex(const Vec3& p, const Vec3& n, double s, double t) { return {p, n, Vec2{s, t}}; }

void push(std::vector<TriangleDesc>& out, const VertexDesc& a, const VertexDesc& b, const VertexDesc& c, int material) {
  TriangleDesc tri;
  tri.v[0] = a;
  tri.v[1] = b;
  tri.v[2] = c;
  tri.material = material;
  tri.hasUv = true;
  out.push_back(tri);
}

// A right-handed frame (u, w, axis): angle θ runs counter-clockwise seen from the top, which
// with the vertex orders below makes every triangle face outward.
struct RingFrame {
  Vec3 u, w;
  explicit RingFrame(const Vec3& axis) {
    const Vec3 a = vabs(axis);
    const Vec3 helper = (a.x <= a.y && a.x <= a.z) ? Vec3{1, 0, 0} : (a.y <= a.z ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
    u = normalize(cross(helper, axis));
    w = cross(axis, u);
  }
  Vec3 radial(double theta) const { return u * std::cos(theta) + w * std::sin(theta); }
};

double angleOf(int i, int segments) { return 2.0 * std::numbers::pi * double(i) / double(segments); }

// The flat disc closing a cylinder or cone: a fan around the centre. facingAxis says whether
// the disc's outside is along +axis (top) or −axis (base).
void disc(const Vec3& centre, const Vec3& axis, const RingFrame& frame, double radius, bool facingAxis, int material,
          int segments, std::vector<TriangleDesc>& out) {
  const Vec3 n = facingAxis ? axis : -axis;
  const VertexDesc mid = vertex(centre, n, 0.5, 0.5);
  for (int i = 0; i < segments; ++i) {
    const double t0 = angleOf(i, segments), t1 = angleOf(i + 1, segments);
    const Vec3 r0 = frame.radial(t0), r1 = frame.radial(t1);
    const VertexDesc a = vertex(centre + r0 * radius, n, 0.5 + 0.5 * std::cos(t0), 0.5 + 0.5 * std::sin(t0));
    const VertexDesc b = vertex(centre + r1 * radius, n, 0.5 + 0.5 * std::cos(t1), 0.5 + 0.5 * std::sin(t1));
    if (facingAxis)
      push(out, mid, a, b, material);
    else
      push(out, mid, b, a, material);
  }
}

}  // namespace

void tessellateBox(const Vec3& center, const Vec3& size, int material, std::vector<TriangleDesc>& out) {
  const Vec3 h = size * 0.5;
  // For each axis and sign: the face's normal and two in-face directions (s, t) with s × t = n.
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      Vec3 n, s, t;
      n[axis] = sign;
      s[(axis + 1) % 3] = 1;
      t[(axis + 2) % 3] = 1;
      if (sign < 0) s = -s;
      const Vec3 c = center + Vec3(n.x * h.x, n.y * h.y, n.z * h.z);
      const Vec3 ds = Vec3(s.x * h.x, s.y * h.y, s.z * h.z);
      const Vec3 dt = Vec3(t.x * h.x, t.y * h.y, t.z * h.z);
      const VertexDesc p00 = vertex(c - ds - dt, n, 0, 0);
      const VertexDesc p10 = vertex(c + ds - dt, n, 1, 0);
      const VertexDesc p11 = vertex(c + ds + dt, n, 1, 1);
      const VertexDesc p01 = vertex(c - ds + dt, n, 0, 1);
      push(out, p00, p10, p11, material);
      push(out, p00, p11, p01, material);
    }
  }
}

void tessellateCylinder(const RoundSolid& solid, int material, std::vector<TriangleDesc>& out, int segments) {
  const RingFrame frame(solid.axis);
  const Vec3 base = solid.center - solid.axis * solid.halfLength;
  const Vec3 top = solid.center + solid.axis * solid.halfLength;
  for (int i = 0; i < segments; ++i) {
    const double t0 = angleOf(i, segments), t1 = angleOf(i + 1, segments);
    const Vec3 n0 = frame.radial(t0), n1 = frame.radial(t1);
    const double s0 = double(i) / segments, s1 = double(i + 1) / segments;
    const VertexDesc b0 = vertex(base + n0 * solid.radius, n0, s0, 0);
    const VertexDesc b1 = vertex(base + n1 * solid.radius, n1, s1, 0);
    const VertexDesc u0 = vertex(top + n0 * solid.radius, n0, s0, 1);
    const VertexDesc u1 = vertex(top + n1 * solid.radius, n1, s1, 1);
    push(out, b0, b1, u1, material);
    push(out, b0, u1, u0, material);
  }
  disc(top, solid.axis, frame, solid.radius, true, material, segments, out);
  disc(base, solid.axis, frame, solid.radius, false, material, segments, out);
}

void tessellateCone(const RoundSolid& solid, int material, std::vector<TriangleDesc>& out, int segments) {
  const RingFrame frame(solid.axis);
  const Vec3 base = solid.center - solid.axis * solid.halfLength;
  const Vec3 apex = solid.center + solid.axis * solid.halfLength;
  const double height = 2 * solid.halfLength;
  // The side's normal leans toward the apex by the slope radius / height.
  auto sideNormal = [&](double theta) { return normalize(frame.radial(theta) * height + solid.axis * solid.radius); };
  for (int i = 0; i < segments; ++i) {
    const double t0 = angleOf(i, segments), t1 = angleOf(i + 1, segments);
    const double tm = 0.5 * (t0 + t1);
    const double s0 = double(i) / segments, s1 = double(i + 1) / segments;
    const VertexDesc b0 = vertex(base + frame.radial(t0) * solid.radius, sideNormal(t0), s0, 0);
    const VertexDesc b1 = vertex(base + frame.radial(t1) * solid.radius, sideNormal(t1), s1, 0);
    // The apex has no single normal; each sliver takes the one halfway round its own edge.
    const VertexDesc tip = vertex(apex, sideNormal(tm), 0.5 * (s0 + s1), 1);
    push(out, b0, b1, tip, material);
  }
  disc(base, solid.axis, frame, solid.radius, false, material, segments, out);
}

}  // namespace raygrid
