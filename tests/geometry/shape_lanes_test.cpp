// The lane tests against the scalar ones: exactly intersectSphere's and intersectPlane's answers
// over many scales, far from the origin, rays grazing a sphere or from inside it, along, parallel
// to and from on a plane, zero and non-finite directions, limits just before, at and past the
// hit and infinite ones.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>

#include "raygrid/geometry/plane.h"
#include "raygrid/geometry/shape_lanes.h"
#include "raygrid/geometry/sphere.h"

namespace raygrid {
namespace {

struct Draw {
  std::mt19937_64 engine{77};
  double in(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine); }
  Vec3 point(double half) { return {in(-half, half), in(-half, half), in(-half, half)}; }
  Vec3 unit() {
    for (;;) {
      const Vec3 v = point(1);
      if (lengthSquared(v) > 1e-4 && lengthSquared(v) <= 1) return normalize(v);
    }
  }
};

// A ray that passes the sphere at `offset` radii from its centre (1 grazes it), from `back` away.
Ray passing(Draw& draw, const Sphere& s, double offset, double back) {
  const Vec3 dir = draw.unit();
  Vec3 side = cross(dir, draw.unit());
  side = normalize(side);
  const Vec3 closest = s.center + side * (s.radius * offset);
  return Ray{closest - dir * (back * s.radius), dir * draw.in(0.5, 2)};  // not unit on purpose
}

// Lane k of `lanes` holds `ray`.
void place(RayLanes& lanes, int k, const Ray& ray) {
  for (int a = 0; a < 3; ++a) {
    lanes.o[a][k] = ray.origin[a];
    lanes.d[a][k] = ray.dir[a];
  }
}

// A limit around a hit at t, by `choice`: just before it, at it, just past it, far past it,
// infinite; infinite without a hit.
double limitAround(bool meets, double t, int choice) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (!meets || choice == 4) return kInf;
  return choice == 0   ? std::nextafter(t, -kInf)
         : choice == 1 ? t
         : choice == 2 ? std::nextafter(t, kInf)
                       : std::abs(t) * 10;
}

// The scalar test's answers for the lanes of `todo` (bit k: scalar(k)), each checked against
// the lanes' mask `met`.
template <class Scalar>
unsigned expectScalarAnswers(unsigned met, unsigned todo, int packet, Scalar&& scalar) {
  unsigned answers = 0;
  for (int k = 0; k < RayLanes::kWidth; ++k) {
    const bool hit = (todo >> k & 1) && scalar(k);
    EXPECT_EQ(bool(met >> k & 1), hit) << "packet " << packet << " lane " << k;
    answers |= unsigned(hit) << k;
  }
  return answers;
}

TEST(SphereLanes, SameAnswersAsTheScalarTest) {
  if (!shapeLanesAvailable()) GTEST_SKIP() << "no AVX-512 here: the lane tests are never called";
  Draw draw;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int hits = 0, misses = 0, grazing = 0;
  for (int p = 0; p < 20000; ++p) {
    const double scale = std::pow(10.0, draw.in(-6, 8));
    Sphere s;
    s.center = draw.point(1) * scale + (p % 3 == 0 ? Vec3{4e4, -4e4, 4e4} : Vec3{});
    s.radius = scale * draw.in(0.1, 1);
    RayLanes lanes;
    Ray rays[RayLanes::kWidth];
    for (int k = 0; k < RayLanes::kWidth; ++k) {
      const int kind = (p + k) % 8;
      if (kind < 3)  // grazing: within a few ulps of tangent, either side
        rays[k] = passing(draw, s, 1 + draw.in(-1e-14, 1e-14), draw.in(-3, 3));
      else if (kind < 5)
        rays[k] = passing(draw, s, draw.in(0, 3), draw.in(-3, 3));
      else if (kind == 5)  // from inside or near, any way
        rays[k] = Ray{s.center + draw.point(1.5 * s.radius), draw.unit()};
      else if (kind == 6)
        rays[k] = Ray{s.center + draw.point(3 * s.radius), Vec3{}};  // no direction
      else
        rays[k] = Ray{s.center + draw.point(3 * s.radius), (p & 1) ? Vec3{kInf, 0, 1} : Vec3{std::nan(""), 1, 0}};
      double t = 0;
      const bool meets = intersectSphere(s, rays[k], 0, kInf, t);
      lanes.tmax[k] = limitAround(meets, t, (p / 8 + k) % 5);
      place(lanes, k, rays[k]);
    }
    const unsigned todo = p % 4 == 0 ? unsigned(draw.in(0, 65536)) : 0xffffu;
    const unsigned met = roundSphereHits(s.center.x, s.center.y, s.center.z, s.radius, lanes, todo);
    const unsigned answers = expectScalarAnswers(met, todo, p, [&](int k) {
      double t;
      return intersectSphere(s, rays[k], 0, lanes.tmax[k], t);
    });
    hits += std::popcount(answers);
    misses += std::popcount(todo & ~answers);
    for (int k = 0; k < RayLanes::kWidth; ++k) grazing += (answers >> k & 1) && (p + k) % 8 < 3;
  }
  EXPECT_GT(hits, 20000);
  EXPECT_GT(misses, 20000);
  EXPECT_GT(grazing, 1000);
}

TEST(PlaneLanes, SameAnswersAsTheScalarTest) {
  if (!shapeLanesAvailable()) GTEST_SKIP() << "no AVX-512 here: the lane tests are never called";
  Draw draw;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int hits = 0, misses = 0;
  for (int p = 0; p < 20000; ++p) {
    const double scale = std::pow(10.0, draw.in(-6, 8));
    const Plane plane{draw.point(1) * scale + (p % 3 == 0 ? Vec3{4e4, -4e4, 4e4} : Vec3{}), draw.unit()};
    RayLanes lanes;
    Ray rays[RayLanes::kWidth];
    for (int k = 0; k < RayLanes::kWidth; ++k) {
      const int kind = (p + k) % 8;
      Vec3 o = plane.point + draw.point(3 * scale);
      Vec3 d = draw.unit() * draw.in(0.5, 2);
      if (kind == 0) d = d - plane.normal * dot(d, plane.normal);                // along the plane, or nearly
      if (kind == 1) o = o - plane.normal * dot(o - plane.point, plane.normal);  // from on it
      if (kind == 2) d = Vec3{};
      if (kind == 3) d = (p & 1) ? Vec3{kInf, 0, 1} : Vec3{std::nan(""), 1, 0};
      rays[k] = Ray{o, d};
      double t = 0;
      const bool meets = intersectPlane(plane, Ray{o, d}, -kInf, kInf, t);
      lanes.tmax[k] = limitAround(meets, t, (p / 8 + k) % 5);
      place(lanes, k, rays[k]);
    }
    const unsigned todo = p % 4 == 0 ? unsigned(draw.in(0, 65536)) : 0xffffu;
    const unsigned met = planeHits(plane.point.x, plane.point.y, plane.point.z, plane.normal.x, plane.normal.y,
                                   plane.normal.z, lanes, todo);
    const unsigned answers = expectScalarAnswers(met, todo, p, [&](int k) {
      double t;
      return intersectPlane(plane, rays[k], 0, lanes.tmax[k], t);
    });
    hits += std::popcount(answers);
    misses += std::popcount(todo & ~answers);
  }
  EXPECT_GT(hits, 20000);
  EXPECT_GT(misses, 20000);
}

}  // namespace
}  // namespace raygrid
