// The per-ray visitors of the grid's queries: the leaf loop, nearest hit with the brute force's
// tie rule, and any hit. Private to the accel layer: shared by the single-ray and packet queries.
#pragma once

#include <bit>
#include <cstdint>

#include "raygrid/accel/grid/grid.h"
#include "raygrid/accel/grid/walk.h"
#include "raygrid/geometry/triangle_pair.h"

namespace raygrid::gridvisit {

// What both queries share: the data they read, their counters and mailbox, and the loop over a
// leaf cell's references. Derived supplies test(ref) for spheres and testPair(a, b) for two
// triangles, each returning true when the walk may stop at once, and mayStop(tExit), asked after
// every cell. A leaf holds its triangles first, an even number of them (leaf_pairs.h: an odd
// run repeats its last triangle), so they go two at a time through the SSE2 test with no scalar
// test and no branch for an odd one out; then its spheres. Only spheres go through the mailbox:
// two triangles are cheaper to test again than to look up (docs/grid.md, "Traversal", Mailbox),
// and a repeated test cannot change the answer.
template <class Derived>
struct CellVisitor {
  CellVisitor(const Grid::Leaves& l, const Triangle* tr, const Sphere* sp, const Ray& r, double tm)
      : leaves(l),
        triangles(tr),
        spheres(sp),
        ray(r),
        pairRay(r),
        quadRay{{r.origin.x, r.origin.y, r.origin.z}, {r.dir.x, r.dir.y, r.dir.z}},
        tmax(tm) {}

  Grid::Leaves leaves;
  const Triangle* triangles;
  const Sphere* spheres;
  const Ray& ray;
  PairRay pairRay;
  QuadRay quadRay;
  double tmax;
  std::uint64_t cells = 0, tests = 0;
  Mailbox mailbox;

  // Leaf cell `cell`, which the ray leaves at tExit.
  bool leaf(std::uint32_t cell, double tExit) {
    Derived& self = static_cast<Derived&>(*this);
    const std::uint32_t first = leaves.offsets[cell];
    std::uint32_t i = first & gridleaf::kOffsetMask;
    const std::uint32_t end = leaves.offsets[cell + 1] & gridleaf::kOffsetMask;
    if (first & gridleaf::kBlocked) {
      const std::uint32_t block = leaves.refs[i], blocks = leaves.refs[i + 1];
      i += 2;
      for (std::uint32_t b = block; b < block + blocks; ++b, i += 4)
        if (self.testQuad(leaves.quads[b], leaves.refs + i)) return true;
    }
    for (; i < end; i += 2) {
      const std::uint32_t ref = leaves.refs[i];
      if (ref & gridref::kSphereBit) break;
      if (self.testPair(ref, leaves.refs[i + 1])) return true;
    }
    for (; i < end; ++i) {
      const std::uint32_t ref = leaves.refs[i];
      if ((ref & gridref::kMultiCellBit) && !mailbox.firstVisit(ref)) continue;
      if (self.test(ref)) return true;
    }
    return self.mayStop(tExit);
  }
};

// Nearest hit with the brute force's answer on ties: among equal t the smallest reference key
// (triangles before spheres, each by index) wins, as in a loop that accepts only t < best.
// The order of the tests does not change the answer, so spheres go at once and triangles in
// pairs, and a primitive tested twice changes nothing.
struct NearestVisitor : CellVisitor<NearestVisitor> {
  NearestVisitor(const Grid::Leaves& l, const Triangle* tr, const Sphere* sp, const Ray& r, double tm)
      : CellVisitor(l, tr, sp, r, tm), limit(tm) {}

  double limit;  // exclusive bound for candidates: tmax, then just above the best t
  bool found = false;
  Hit best;
  std::uint32_t bestKey = 0;

  void accept(double t, std::uint32_t key, PrimRef prim, double u, double v) {
    // t < limit means t <= best.t; equal t goes to the smaller key.
    if (found && t == best.t && key > bestKey) return;
    found = true;
    best = Hit{t, prim, u, v};
    bestKey = key;
    // nextafter(t, +inf) for the positive, finite t of a hit, without the library call.
    limit = std::bit_cast<double>(std::bit_cast<std::uint64_t>(t) + 1);
  }

  bool test(std::uint32_t ref) {
    ++tests;
    const std::uint32_t index = ref & gridref::kIndexMask;
    double t, u, v;
    if (ref & gridref::kSphereBit) {
      if (intersectSphere(spheres[index], ray, 0, limit, t))
        accept(t, gridref::key(ref), {PrimKind::Sphere, index}, 0, 0);
    } else if (intersectTriangle(triangles[index], ray, 0, limit, t, u, v)) {
      accept(t, gridref::key(ref), {PrimKind::Triangle, index}, u, v);
    }
    return false;  // a nearer hit may lie further on in the cell
  }

  // Both in one go; the result is the same as testing a then b, since b is checked against
  // the limit a may have lowered.
  bool testPair(std::uint32_t a, std::uint32_t b) {
    tests += 2;
    double t[2], u[2], v[2];
    const std::uint32_t ia = a & gridref::kIndexMask, ib = b & gridref::kIndexMask;
    const int mask = intersectTrianglePair(triangles[ia], triangles[ib], pairRay, limit, t, u, v);
    if (mask & 1) accept(t[0], gridref::key(a), {PrimKind::Triangle, ia}, u[0], v[0]);
    if ((mask & 2) && t[1] < limit) accept(t[1], gridref::key(b), {PrimKind::Triangle, ib}, u[1], v[1]);
    return false;
  }

  // Four triangles of a block, refs their references: the same as testing them one by one.
  bool testQuad(const TriangleQuad& q, const std::uint32_t* refs) {
    tests += 4;
    double t[4], u[4], v[4];
    const int mask = intersectTriangleQuadAvx(q, quadRay, limit, t, u, v);
    for (int k = 0; k < 4; ++k)
      if ((mask >> k & 1) && t[k] < limit)
        accept(t[k], gridref::key(refs[k]), {PrimKind::Triangle, refs[k] & gridref::kIndexMask}, u[k], v[k]);
    return false;
  }

  // Every primitive that could be hit before tExit overlaps a cell visited so far (or is an
  // outlier, all tested before the walk).
  bool mayStop(double tExit) const { return (found ? best.t : tmax) <= tExit; }
};

// Any hit in (0, tmax): the first one ends the query.
struct AnyVisitor : CellVisitor<AnyVisitor> {
  using CellVisitor::CellVisitor;

  bool hit = false;

  bool test(std::uint32_t ref) {
    ++tests;
    const std::uint32_t index = ref & gridref::kIndexMask;
    double t, u, v;
    hit = (ref & gridref::kSphereBit) ? intersectSphere(spheres[index], ray, 0, tmax, t)
                                      : intersectTriangle(triangles[index], ray, 0, tmax, t, u, v);
    return hit;
  }

  bool testPair(std::uint32_t a, std::uint32_t b) {
    tests += 2;
    double t[2], u[2], v[2];
    hit = intersectTrianglePair(triangles[a & gridref::kIndexMask], triangles[b & gridref::kIndexMask], pairRay, tmax,
                                t, u, v) != 0;
    return hit;
  }

  bool testQuad(const TriangleQuad& q, const std::uint32_t*) {
    tests += 4;
    double t[4], u[4], v[4];
    hit = intersectTriangleQuadAvx(q, quadRay, tmax, t, u, v) != 0;
    return hit;
  }

  bool mayStop(double tExit) const { return tmax <= tExit; }
};

}  // namespace raygrid::gridvisit
