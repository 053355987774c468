// Packets of 8 and 16 coherent rays: the choice of kernel (the frustum kernel of walk_frustum.h
// where the processor has AVX-512), and the lanes kernel: up to eight rays walked through the top
// level together, slice by slice along the packet's dominant axis (Wald et al., "Ray Tracing
// Animated Scenes using Coherent Grid Traversal", 2006), each cell's triangles tested against the
// packet's rays in SSE2 or AVX lanes.
#include <emmintrin.h>

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>
#include <type_traits>

#include "raygrid/accel/grid/build_distances.h"
#include "raygrid/accel/grid/grid.h"
#include "raygrid/accel/grid/walk_frustum.h"
#include "raygrid/accel/grid/walk_visitors.h"
#include "raygrid/geometry/triangle_rays.h"

namespace raygrid {

namespace {

using gridvisit::AnyVisitor;
using gridvisit::NearestVisitor;

constexpr int kN = Grid::kPacketSize;
static_assert(kN == 8, "the lane kernels take eight rays");
static_assert(sizeof(Triangle) == 9 * sizeof(double) && std::is_standard_layout_v<Triangle>,
              "the lane kernels read a Triangle as its nine doubles");

// The AVX kernel where the processor has it. RAYGRID_SIMD is read at the first packet query of the
// process (quadTestAvailable reads it at every call, which would cost a packet more than its
// setup); both kernels give the same answers bit for bit.
bool packetLanesAvx() {
  static const bool avx = quadTestAvailable();
  return avx;
}

// The widest frustum, in cells of a slice at either end, that a packet is walked together with:
// a wider one costs shadow rays more cells than their rays share, a narrower one splits packets
// that would share them (docs/performance.md, "Levers tried").
constexpr int kPacketMaxCells = 8;
// The most slices apart that a packet's rays may start (shadow rays leave surfaces at different
// depths, and the frustum covers each ray's line from the first start on): one slice sends the
// staggered shadow packets ray by ray and keeps the primary ones together (docs/performance.md,
// "Levers tried").
constexpr int kPacketMaxStagger = 1;
// At most this many rays meeting an unsplit cell's box test its leaf ray by ray, as single rays
// do (four triangles a test in its blocks, two in pairs), rather than one triangle against lanes
// mostly empty (docs/performance.md, "Levers tried").
constexpr int kFewRays = 2;
// The widest spread of a packet's origins, in cells on any axis, before its plan: wider ones
// (shadow rays leaving different surfaces) go ray by ray at once, for a few instructions rather
// than the whole plan (docs/performance.md, "Levers tried").
constexpr double kMaxOriginSpread = 0.5;

// What the packet walk reads of the grid; Grid fills it (its members are private).
struct PacketGrid {
  WalkLevel top;
  double hi[3];                  // the grid box's upper corner (top.lo is the lower)
  const std::uint8_t* distance;  // the packet's octant's field
  const GridTopCell* cells;
  const Triangle* triangles;
  Vec3 frameGrowth, boxStep;
  bool avx;
};

// The two queries differ in what a ray keeps and when it is done; the walk is the same.
double laneLimit(const NearestVisitor& v) { return v.limit; }
double laneLimit(const AnyVisitor& v) { return v.tmax; }
// A triangle hit of a lane (t < the lane's limit); true when the ray needs nothing more.
bool acceptLane(NearestVisitor& v, std::uint32_t ref, double t, double u, double w) {
  v.accept(t, gridref::key(ref), {PrimKind::Triangle, ref & gridref::kIndexMask}, u, w);
  return false;
}
bool acceptLane(AnyVisitor& v, std::uint32_t, double, double, double) {
  v.hit = true;
  return true;
}
bool rayDone(const NearestVisitor&) { return false; }  // done only once its slice is
bool rayDone(const AnyVisitor& v) { return v.hit; }

// The packet's rays lane by lane, and each ray's state: its visitor (best hit, limit, mailbox:
// exactly what the single-ray query keeps), its clip [tLow, t1] to the grid, its first and last
// slice and, in the current slice, its part of the ray; and the walk's plan (planPacket).
template <class Visitor>
struct Packet {
  Visitor* vis = nullptr;
  unsigned alive = 0;  // rays still walking
  RayLanes8 lanes;
  double inv[3][kN];
  double tLow[kN], t1[kN];
  double sLo[kN], sHi[kN];  // the ray's part of the slice
  int first[kN], last[kN];  // by rank: rank r is slice r along +a, n − 1 − r along −a
  int a = 0, sign[3] = {1, 1, 1};
  double base[kN], delta[kN];                 // the faces of axis a: face j at base + j·delta
  int start = 0, end = -1;                    // the ranks of the slices walked
  double minA[2], maxA[2], minB[2], maxB[2];  // the frustum (walkPacket)
  std::uint64_t cells = 0;
};

// Cell of axis `axis` holding the point at t, clamped: Grid::walk's cellAt.
inline int cellAt(const WalkLevel& g, double o, double d, double t, int axis) {
  return int(std::clamp((o + d * t - g.lo[axis]) * g.ics[axis], 0.0, double(g.n[axis] - 1)));
}

// An unsplit occupied cell's leaf against the rays of `mask`: each triangle once against all of
// them, in lanes (the leaf's pair padding repeats its last triangle; the repeat is skipped), then
// the spheres ray by ray through each ray's mailbox, as the single-ray leaf loop does.
template <class Visitor>
void leafLanes(const PacketGrid& g, const Grid::Leaves& leaves, Packet<Visitor>& p, std::uint32_t leaf, unsigned mask) {
  const std::uint32_t first = leaves.offsets[leaf];
  std::uint32_t i = (first & gridleaf::kOffsetMask) + (first & gridleaf::kBlocked ? 2 : 0);
  const std::uint32_t end = leaves.offsets[leaf + 1] & gridleaf::kOffsetMask;
  alignas(32) double limit[kN];
  for (int k = 0; k < kN; ++k) limit[k] = laneLimit(p.vis[k]);
  auto groupsOf = [&](unsigned m) {
    return g.avx ? unsigned((m & 0x0f) != 0) | unsigned((m & 0xf0) != 0) << 1
                 : unsigned((m & 0x03) != 0) | unsigned((m & 0x0c) != 0) << 1 | unsigned((m & 0x30) != 0) << 2 |
                       unsigned((m & 0xc0) != 0) << 3;
  };
  unsigned groups = groupsOf(mask);
  const int lanes = std::popcount(mask);
  std::uint32_t previous = gridref::kSphereBit;
  for (; i < end; ++i) {
    const std::uint32_t ref = leaves.refs[i];
    if (ref & gridref::kSphereBit) break;
    if (ref == previous) continue;
    previous = ref;
    const Triangle& tri = g.triangles[ref & gridref::kIndexMask];
    alignas(32) double t[kN], u[kN], v[kN];
    unsigned hits = unsigned(g.avx ? intersectTriangleRaysAvx(&tri.p0.x, p.lanes, groups, limit, t, u, v)
                                   : intersectTriangleRaysSse2(tri, p.lanes, groups, limit, t, u, v)) &
                    mask;
    p.vis[std::countr_zero(mask)].tests += std::uint64_t(lanes);
    if (!hits) continue;
    bool finished = false;
    for (; hits; hits &= hits - 1) {
      const int k = std::countr_zero(hits);
      if (acceptLane(p.vis[k], ref, t[k], u[k], v[k])) {
        mask &= ~(1u << k);
        finished = true;
      }
      limit[k] = laneLimit(p.vis[k]);
    }
    if (finished) {
      if (!mask) return;
      groups = groupsOf(mask);
    }
  }
  for (; i < end; ++i) {
    const std::uint32_t ref = leaves.refs[i];
    for (unsigned m = mask; m; m &= m - 1) {
      const int k = std::countr_zero(m);
      Visitor& vis = p.vis[k];
      if ((ref & gridref::kMultiCellBit) && !vis.mailbox.firstVisit(ref)) continue;
      if (vis.test(ref)) mask &= ~(1u << k);
    }
  }
}

// A split occupied cell: each ray of `mask` walks its nested grid alone over [c0[k], c1[k]], as
// the single-ray walk does.
template <class Visitor>
void nestedWalks(const PacketGrid& g, const GridTopCell& tc, const double cellLo[3], Packet<Visitor>& p, unsigned mask,
                 const double* c0, const double* c1) {
  WalkLevel nested;
  for (int a = 0; a < 3; ++a) {
    nested.lo[a] = cellLo[a];
    nested.cs[a] = g.top.cs[a] / tc.n[a];
    nested.ics[a] = tc.n[a] * g.top.ics[a];
    nested.n[a] = tc.n[a];
  }
  for (; mask; mask &= mask - 1) {
    const int k = std::countr_zero(mask);
    Visitor& vis = p.vis[k];
    const double org[3] = {p.lanes.o[0][k], p.lanes.o[1][k], p.lanes.o[2][k]};
    const double dir[3] = {p.lanes.d[0][k], p.lanes.d[1][k], p.lanes.d[2][k]};
    const double inv[3] = {p.inv[0][k], p.inv[1][k], p.inv[2][k]};
    auto leafCell = [&](std::ptrdiff_t l, int, int, int, double, double tLeafExit) {
      ++vis.cells;
      return vis.leaf(tc.firstLeaf + std::uint32_t(l), tLeafExit);
    };
    walkCells<false>(nested, nullptr, org, dir, inv, c0[k], c1[k], leafCell);
  }
}

// The cell of lateral axis `axis` holding coordinate x, clamped as Grid::walk's cells are.
inline int lateralCell(const PacketGrid& g, int axis, double x) {
  return int(std::clamp((x - g.top.lo[axis]) * g.top.ics[axis], 0.0, double(g.top.n[axis] - 1)));
}

// What the frustum covers of lateral axis l (0: axis a + 1, 1: a + 2) between the faces j and j + 1
// from the start.
template <class Visitor>
void frustumSpan(const Packet<Visitor>& p, int l, int j, double& lo, double& hi) {
  lo = std::min(p.minA[l] + j * p.minB[l], p.minA[l] + (j + 1) * p.minB[l]);
  hi = std::max(p.maxA[l] + j * p.maxB[l], p.maxA[l] + (j + 1) * p.maxB[l]);
}

// Where ray k enters and leaves slice s of the n along axis p.a: its faces, base + j·delta, the
// grid's first and last slices open (as the single walk clamps its cells).
template <class Visitor>
double sliceEntry(const Packet<Visitor>& p, int n, int k, int s) {
  const int sa = p.sign[p.a];
  return s == (sa > 0 ? 0 : n - 1) ? -kInfinity : p.base[k] + (sa > 0 ? s : s + 1) * p.delta[k];
}
template <class Visitor>
double sliceExit(const Packet<Visitor>& p, int n, int k, int s) {
  const int sa = p.sign[p.a];
  return s == (sa > 0 ? n - 1 : 0) ? kInfinity : p.base[k] + (sa > 0 ? s + 1 : s) * p.delta[k];
}

// The walk. Slice by slice along axis `a` (every ray's component there has the sign `sa`), the
// rays bounded by a frustum: on each other axis the coordinate of ray k at the j-th face from the
// start is A_k + j·B_k, so min A + j·min B and max A + j·max B bound every ray (j ≥ 0), and the
// cells between those bounds at a slice's two faces, clamped as the single walk clamps its cells,
// hold every cell a ray crosses there (up to the rounding the cells' overlap margin covers: grid.md,
// "Packets"). That costs the same whatever the number of rays. Each occupied cell of the rectangle
// is then tested against the rays in the slice that meet its box, over each ray's part of the slice,
// [max(tLow, entry), min(t1, exit)], entry and exit its slice faces (base + j·delta, the single
// walk's boundary arithmetic; the first and last slices are open), so that consecutive slices split
// each ray exactly. A ray is done after a slice once its nearest hit is no further than its part's
// end (or the slice is its last): every primitive it could hit before lies in a slice already
// tested. An empty rectangle at distance d ≥ 2 in the octant's field lets the walk leap the slices
// whose rectangles stay inside the empty box from it to d − 1 cells further along each axis.
template <class Visitor>
void walkPacket(const PacketGrid& g, const Grid::Leaves& leaves, Packet<Visitor>& p) {
  const int a = p.a, sa = p.sign[a], n = g.top.n[a];
  const int lat[2] = {(a + 1) % 3, (a + 2) % 3};
  const int* sign = p.sign;
  const int *first = p.first, *last = p.last;
  const int start = p.start, end = p.end;
  auto entryOf = [&](int k, int s) { return sliceEntry(p, n, k, s); };
  auto exitOf = [&](int k, int s) { return sliceExit(p, n, k, s); };
  auto cellOf = [&](int l, double x) { return lateralCell(g, lat[l], x); };
  auto span = [&](int l, int j, double& lo, double& hi) { frustumSpan(p, l, j, lo, hi); };
  const std::ptrdiff_t stride[3] = {1, g.top.n[0], std::ptrdiff_t(g.top.n[0]) * g.top.n[1]};
  const int b = lat[0], c = lat[1];
  int nextLast = start;  // no ray of those alive ends before this rank
  for (int r = start; r <= end && p.alive; ++r) {
    const int s = sa > 0 ? r : n - 1 - r, j = r - start;
    double extLo[2], extHi[2];
    span(0, j, extLo[0], extHi[0]);
    span(1, j, extLo[1], extHi[1]);
    const int rb0 = cellOf(0, extLo[0]), rb1 = cellOf(0, extHi[0]);
    const int rc0 = cellOf(1, extLo[1]), rc1 = cellOf(1, extHi[1]);
    unsigned present = 0;  // the alive rays in this slice, their parts computed at its first occupied cell
    bool parts = false;
    int dmin = 255;
    for (int jc = rc0; jc <= rc1; ++jc)
      for (int jb = rb0; jb <= rb1; ++jb) {
        const std::ptrdiff_t cell = s * stride[a] + jb * stride[b] + jc * stride[c];
        ++p.cells;
        const int d = g.distance[cell];
        dmin = std::min(dmin, d);
        if (d != 0) continue;
        const GridTopCell tc = g.cells[cell];
        int idx[3];
        idx[a] = s;
        idx[b] = jb;
        idx[c] = jc;
        double cellLo[3], boxLo[3], boxHi[3];
        for (int ax = 0; ax < 3; ++ax) {
          cellLo[ax] = g.top.lo[ax] + idx[ax] * g.top.cs[ax];
          const double frameLo = cellLo[ax] - g.frameGrowth[ax];
          boxLo[ax] = frameLo + tc.box[ax] * g.boxStep[ax];
          boxHi[ax] = frameLo + tc.box[3 + ax] * g.boxStep[ax];
        }
        // The whole frustum's part of the slice beside the box: no ray meets it.
        if (boxHi[b] < extLo[0] || boxLo[b] > extHi[0] || boxHi[c] < extLo[1] || boxLo[c] > extHi[1]) continue;
        if (!parts) {
          parts = true;
          for (int k = 0; k < kN; ++k) {
            present |= unsigned((p.alive >> k & 1) && r >= first[k] && r <= last[k]) << k;
            p.sLo[k] = std::max(p.tLow[k], entryOf(k, s));
            p.sHi[k] = std::min(p.t1[k], exitOf(k, s));
          }
        }
        // The single walk's clip to the cell's box, over each ray's part of the slice: every lane
        // at once, without branches, so that the compiler puts lanes in vector registers.
        double c0[kN], c1[kN];
        unsigned mask = 0;
        for (int k = 0; k < kN; ++k) {
          double t0 = p.sLo[k], t1 = p.sHi[k];
          for (int ax = 0; ax < 3; ++ax) {
            const double inv = p.inv[ax][k], o = p.lanes.o[ax][k];
            const double tLo = (boxLo[ax] - o) * inv, tHi = (boxHi[ax] - o) * inv;
            const double tNear = inv >= 0 ? tLo : tHi, tFar = inv >= 0 ? tHi : tLo;
            t0 = tNear > t0 ? tNear : t0;
            t1 = tFar < t1 ? tFar : t1;
          }
          c0[k] = t0;
          c1[k] = t1;
        }
        for (int k = 0; k < kN; ++k) mask |= unsigned(c0[k] <= c1[k]) << k;
        mask &= present & p.alive;
        if (!mask) continue;
        if (tc.n[0] == 1 && tc.n[1] == 1 && tc.n[2] == 1 && std::popcount(mask) <= kFewRays)
          // -∞: the leaf loop's own stopping rule has no say; the slice's end decides.
          for (unsigned m = mask; m; m &= m - 1) (void)p.vis[std::countr_zero(m)].leaf(tc.firstLeaf, -kInfinity);
        else if (tc.n[0] == 1 && tc.n[1] == 1 && tc.n[2] == 1)
          leafLanes(g, leaves, p, tc.firstLeaf, mask);
        else
          nestedWalks(g, tc, cellLo, p, mask, c0, c1);
        for (unsigned m = mask; m; m &= m - 1)
          if (rayDone(p.vis[std::countr_zero(m)])) p.alive &= ~(1u << std::countr_zero(m));
      }
    for (unsigned m = present & p.alive; m; m &= m - 1) {
      const int k = std::countr_zero(m);
      if (p.vis[k].mayStop(p.sHi[k])) p.alive &= ~(1u << k);
    }
    if (r >= nextLast) {
      nextLast = end;
      for (unsigned m = p.alive; m; m &= m - 1) {
        const int k = std::countr_zero(m);
        if (r >= last[k])
          p.alive &= ~(1u << k);
        else
          nextLast = std::min(nextLast, last[k]);
      }
    }
    if (dmin < 2) continue;
    // Every cell of the rectangle is empty, and so is the box from it to dmin − 1 cells further
    // along each axis in the rays' directions (the union of the cells' empty cubes): the slices
    // whose rectangles stay inside that box are skipped.
    const int hiB = sign[b] > 0 ? rb1 + dmin - 1 : rb1, loB = sign[b] > 0 ? rb0 : rb0 - dmin + 1;
    const int hiC = sign[c] > 0 ? rc1 + dmin - 1 : rc1, loC = sign[c] > 0 ? rc0 : rc0 - dmin + 1;
    // Whether the rectangle of the slice jj from the start lies in the box. Each frustum bound moves
    // one way only (the rays' components share their signs, and rounding is monotonic), so once
    // a slice leaves the box the later ones do too: a binary search finds the last inside.
    auto inside = [&](int jj) {
      double lo0, hi0, lo1, hi1;
      span(0, jj, lo0, hi0);
      span(1, jj, lo1, hi1);
      return cellOf(0, lo0) >= loB && cellOf(0, hi0) <= hiB && cellOf(1, lo1) >= loC && cellOf(1, hi1) <= hiC;
    };
    int skip = 0, most = std::min(dmin - 1, end - r);
    while (skip < most) {
      const int mid = (skip + most + 1) / 2;
      if (inside(j + mid))
        skip = mid;
      else
        most = mid - 1;
    }
    r += skip;
  }
}

// The packet's plan, before any primitive is tested: its eligibility (one octant, and an axis
// every ray moves along, the one the first ray crosses the most cells of, so that the others'
// drift per slice is a cell or so), each ray's clip to the grid box (Grid::walk's slab test, the
// same arithmetic), its first and last slices, and the frustum. False when the packet is to go
// ray by ray: mixed octants, or rays too far apart for their frustum to stay narrow (shadow rays
// from distant surfaces), which would each pay for the others' cells.
template <class Visitor>
bool planPacket(const PacketGrid& g, const Ray* rays, const double* tmax, Packet<Visitor>& p, unsigned todo) {
  const Vec3& d0 = rays[std::countr_zero(todo)].dir;
  const int octant = directionOctant(d0.x, d0.y, d0.z);
  for (unsigned m = todo; m; m &= m - 1) {
    const Vec3& d = rays[std::countr_zero(m)].dir;
    if (directionOctant(d.x, d.y, d.z) != octant) return false;
  }
  // Origins apart (shadow rays from different surfaces) mostly make a frustum too wide or too
  // staggered for the rules below: said before the plan's work, not after it.
  for (int ax = 0; ax < 3; ++ax) {
    const double* o = p.lanes.o[ax];
    __m128d lo = _mm_loadu_pd(o), hi = lo;
    for (int k = 2; k < kN; k += 2) {
      lo = _mm_min_pd(lo, _mm_loadu_pd(o + k));
      hi = _mm_max_pd(hi, _mm_loadu_pd(o + k));
    }
    const __m128d spread = _mm_sub_pd(hi, lo);
    const double cells = std::max(_mm_cvtsd_f64(spread), _mm_cvtsd_f64(_mm_unpackhi_pd(spread, spread)));
    if (cells * g.top.ics[ax] > kMaxOriginSpread) return false;
  }
  const double cross[3] = {std::abs(d0.x) * g.top.ics[0], std::abs(d0.y) * g.top.ics[1], std::abs(d0.z) * g.top.ics[2]};
  const int a = cross[0] >= cross[1] ? (cross[0] >= cross[2] ? 0 : 2) : (cross[1] >= cross[2] ? 1 : 2);
  for (unsigned m = todo; m; m &= m - 1)
    if (rays[std::countr_zero(m)].dir[a] == 0) return false;
  p.a = a;
  for (int ax = 0; ax < 3; ++ax) p.sign[ax] = octant >> ax & 1 ? -1 : 1;
  // Without the single clip's early exit: past t0 > t1 its bounds only tighten, so the rays that
  // pass get the same t0 and t1, and the lanes have no branches.
  for (int k = 0; k < kN; ++k) {
    double t0 = 0, t1 = tmax[todo >> k & 1 ? k : std::countr_zero(todo)];
    for (int ax = 0; ax < 3; ++ax) {
      const double inv = p.inv[ax][k], o = p.lanes.o[ax][k];
      const double a0 = (g.top.lo[ax] - o) * inv, a1 = (g.hi[ax] - o) * inv;
      const double tn = a0 > a1 ? a1 : a0, tf = a0 > a1 ? a0 : a1;
      t0 = tn > t0 ? tn : t0;
      t1 = tf < t1 ? tf : t1;
    }
    p.tLow[k] = t0;
    p.t1[k] = t1;
  }
  for (int k = 0; k < kN; ++k) p.alive |= unsigned(p.tLow[k] <= p.t1[k]) << k;
  p.alive &= todo;
  if (!p.alive) return true;
  const int n = g.top.n[a], sa = p.sign[a];
  const int lat[2] = {(a + 1) % 3, (a + 2) % 3};
  double* base = p.base;
  double* delta = p.delta;
  for (int k = 0; k < kN; ++k) {
    base[k] = (g.top.lo[a] - p.lanes.o[a][k]) * p.inv[a][k];
    delta[k] = g.top.cs[a] * p.inv[a][k];
  }
  auto entryOf = [&](int k, int s) { return sliceEntry(p, n, k, s); };
  auto exitOf = [&](int k, int s) { return sliceExit(p, n, k, s); };
  // The slice that holds t by those faces: the cell of the point, moved by one where rounding put
  // the point across a face.
  auto sliceOf = [&](int k, double t) {
    int s = cellAt(g.top, p.lanes.o[a][k], p.lanes.d[a][k], t, a);
    if (t < entryOf(k, s))
      s -= sa;
    else if (t > exitOf(k, s))
      s += sa;
    return std::clamp(s, 0, n - 1);
  };
  // Slices in walking order: rank r is slice r along +a, n − 1 − r along −a.
  auto rank = [&](int s) { return sa > 0 ? s : n - 1 - s; };
  int* first = p.first;
  int* last = p.last;
  int start = n, end = -1, latest = -1;
  for (unsigned m = p.alive; m; m &= m - 1) {
    const int k = std::countr_zero(m);
    first[k] = rank(sliceOf(k, p.tLow[k]));
    last[k] = rank(sliceOf(k, p.t1[k]));
    start = std::min(start, first[k]);
    end = std::max(end, last[k]);
    latest = std::max(latest, first[k]);
  }
  if (latest - start > kPacketMaxStagger) return false;
  // The frustum, from the start slice's entry face.
  const int startFace = sa > 0 ? start : n - start;
  double *minA = p.minA, *maxA = p.maxA, *minB = p.minB, *maxB = p.maxB;
  p.start = start;
  p.end = end;
  for (int l = 0; l < 2; ++l) {
    const int ax = lat[l];
    minA[l] = minB[l] = kInfinity;
    maxA[l] = maxB[l] = -kInfinity;
    for (unsigned m = p.alive; m; m &= m - 1) {
      const int k = std::countr_zero(m);
      const double o = p.lanes.o[ax][k], d = p.lanes.d[ax][k];
      const double A = o + d * (base[k] + startFace * delta[k]), B = d * (sa * delta[k]);
      minA[l] = std::min(minA[l], A);
      maxA[l] = std::max(maxA[l], A);
      minB[l] = std::min(minB[l], B);
      maxB[l] = std::max(maxB[l], B);
    }
  }
  auto cellOf = [&](int l, double x) { return lateralCell(g, lat[l], x); };
  auto span = [&](int l, int j, double& lo, double& hi) { frustumSpan(p, l, j, lo, hi); };
  for (const int j : {0, end - start}) {
    double lo0, hi0, lo1, hi1;
    span(0, j, lo0, hi0);
    span(1, j, lo1, hi1);
    if ((cellOf(0, hi0) - cellOf(0, lo0) + 1) * (cellOf(1, hi1) - cellOf(1, lo1) + 1) > kPacketMaxCells) return false;
  }
  return true;
}

// The packet's rays lane by lane; lanes of rays not in `todo` repeat a ray that is, so that every
// lane computes finite values (their results are masked off).
template <class Visitor>
void loadLanes(Packet<Visitor>& p, const Ray* rays, unsigned todo) {
  const int any = std::countr_zero(todo);
  for (int k = 0; k < kN; ++k) {
    const Ray& r = rays[todo >> k & 1 ? k : any];
    const double o[3] = {r.origin.x, r.origin.y, r.origin.z}, d[3] = {r.dir.x, r.dir.y, r.dir.z};
    for (int ax = 0; ax < 3; ++ax) {
      p.lanes.o[ax][k] = o[ax];
      p.lanes.d[ax][k] = d[ax];
      p.inv[ax][k] = 1.0 / d[ax];
    }
  }
}

// Rays that the single-ray queries turn away at once give no hit; they are left out of `todo`.
// One test a ray, not six branches: x·0 is 0 for a finite x and NaN for an infinity or a NaN,
// so the sum of the six products is 0 exactly when all six are finite.
bool validRay(double ox, double oy, double oz, double dx, double dy, double dz, double tmax) {
  const double zero = (ox * 0 + oy * 0) + (oz * 0 + dx * 0) + (dy * 0 + dz * 0);
  return (tmax > 0) & (zero == 0);
}

unsigned validRays(const Ray* rays, const double* tmax, unsigned valid) {
  // Lanes not in `valid` are not read (callers may leave them unset).
  unsigned todo = 0;
  for (int k = 0; k < kN; ++k) {
    if (!(valid >> k & 1)) continue;
    const Vec3& o = rays[k].origin;
    const Vec3& d = rays[k].dir;
    todo |= unsigned(validRay(o.x, o.y, o.z, d.x, d.y, d.z, tmax[k])) << k;
  }
  return todo;
}

// Eight visitors on the stack without eight constructions of their mailboxes' tables.
template <class Visitor>
struct Visitors {
  static_assert(std::is_trivially_destructible_v<Visitor>);
  alignas(Visitor) unsigned char storage[kN * sizeof(Visitor)];
  Visitors(const Grid::Leaves& l, const Triangle* tr, const Sphere* sp, const Ray* rays, const double* tmax,
           unsigned todo) {
    const int any = std::countr_zero(todo);
    for (int k = 0; k < kN; ++k) {
      const int j = todo >> k & 1 ? k : any;
      new (storage + k * sizeof(Visitor)) Visitor(l, tr, sp, rays[j], tmax[j]);
    }
  }
  Visitor* data() { return std::launder(reinterpret_cast<Visitor*>(storage)); }
};

// The packet's view of the grid, its distance field that of the first valid ray's octant (the
// packet is walked together only when every ray shares it).
PacketGrid packetGrid(const Box& bounds, const Vec3& cellSize, const Vec3& invCellSize, GridResolution res,
                      const std::uint8_t* distances, const GridTopCell* cells, const Triangle* triangles,
                      const Vec3& frameGrowth, const Vec3& boxStep, const Vec3& d) {
  const std::size_t count = std::size_t(res.nx) * res.ny * res.nz;
  return {{{bounds.lo.x, bounds.lo.y, bounds.lo.z},
           {cellSize.x, cellSize.y, cellSize.z},
           {invCellSize.x, invCellSize.y, invCellSize.z},
           {res.nx, res.ny, res.nz}},
          {bounds.hi.x, bounds.hi.y, bounds.hi.z},
          distances + std::size_t(directionOctant(d.x, d.y, d.z)) * count,
          cells,
          triangles,
          frameGrowth,
          boxStep,
          packetLanesAvx()};
}

// One query over a packet: its visitors, the walk (or the single-ray query `single` ray by ray
// when the packet cannot be walked together), then each ray's answer through `answer`.
template <class Visitor, class Single, class Answer>
unsigned packetQuery(const PacketGrid& g, const Grid::Leaves& leaves, const Sphere* spheres,
                     std::span<const std::uint32_t> outliers, bool gridEmpty, const Ray* rays, const double* tmax,
                     unsigned todo, TraversalStats* stats, Single&& single, Answer&& answer) {
  Packet<Visitor> p;
  loadLanes(p, rays, todo);
  unsigned result = 0;
  if (!gridEmpty && !planPacket(g, rays, tmax, p, todo)) {
    for (unsigned m = todo; m; m &= m - 1)
      if (single(std::countr_zero(m))) result |= 1u << std::countr_zero(m);
    return result;
  }
  Visitors<Visitor> visitors(leaves, g.triangles, spheres, rays, tmax, todo);
  p.vis = visitors.data();
  // The outliers first, as the single-ray queries test them.
  for (unsigned m = todo; m; m &= m - 1) {
    const int k = std::countr_zero(m);
    for (std::uint32_t ref : outliers)
      if (p.vis[k].test(ref)) {
        p.alive &= ~(1u << k);
        break;
      }
  }
  if (p.alive) walkPacket(g, leaves, p);
  std::uint64_t cells = p.cells, tests = 0;
  for (unsigned m = todo; m; m &= m - 1) {
    const int k = std::countr_zero(m);
    cells += p.vis[k].cells;
    tests += p.vis[k].tests;
    if (answer(k, p.vis[k])) result |= 1u << k;
  }
  if (stats) {
    stats->cellsVisited += cells;
    stats->primTests += tests;
  }
  return result;
}

// The frustum kernel (walk_frustum.h) where the processor has AVX-512, unless the environment
// variable RAYGRID_PACKETS is "lanes" or RAYGRID_SIMD is "sse2" (the baseline): then the walk
// above, which is what processors without it run. Read once, at the first packet query.
bool frustumKernel() {
  static const bool on = [] {
    const char* forced = std::getenv("RAYGRID_PACKETS");
    return frustum::available() && packetLanesAvx() && !(forced && std::strcmp(forced, "lanes") == 0);
  }();
  return on;
}

}  // namespace

bool Grid::frustumPackets() { return frustumKernel(); }

namespace {

static_assert(sizeof(frustum::TopCell) == sizeof(GridTopCell) &&
                  offsetof(frustum::TopCell, n) == offsetof(GridTopCell, n) &&
                  offsetof(frustum::TopCell, box) == offsetof(GridTopCell, box),
              "the frustum kernel reads top cells as GridTopCell lays them out");
static_assert(gridref::kSphereBit == 0x80000000u && gridref::kMultiCellBit == 0x40000000u &&
                  gridref::kIndexMask == 0x3fffffffu && gridleaf::kBlocked == 0x80000000u &&
                  gridleaf::kOffsetMask == 0x7fffffffu,
              "the frustum kernel repeats the reference and leaf bits");

static_assert(offsetof(Sphere, center) == 0 && offsetof(Sphere, radius) == 3 * sizeof(double) &&
                  offsetof(Sphere, ellipsoid) == 4 * sizeof(double) &&
                  offsetof(Sphere, cone) == 4 * sizeof(double) + 1 && sizeof(Sphere) % sizeof(double) == 0 &&
                  sizeof(bool) == 1,
              "the frustum kernel reads a sphere's centre, radius and kind as Sphere lays them out");

// Ray k of a packet given as rays or as lanes.
Ray rayOf(const RayLanes& lanes, int k) {
  return Ray{{lanes.o[0][k], lanes.o[1][k], lanes.o[2][k]}, {lanes.d[0][k], lanes.d[1][k], lanes.d[2][k]}};
}
struct SphereLanes {
  const Sphere* spheres;
  const Ray* rays;
  const RayLanes* lanes;  // where rays is null: the walk's lane k is lane k + shift
  int shift;
};
bool sphereLane(const void* context, std::uint32_t index, int k, double limit, double& t) {
  const auto& c = *static_cast<const SphereLanes*>(context);
  return intersectSphere(c.spheres[index], c.rays ? c.rays[k] : rayOf(*c.lanes, k + c.shift), 0, limit, t);
}

// Rays 0–7 and 8–15 of a wide packet as two packets of eight: what intersect16 and occluded16 do
// where the frustum kernel does not take the packet.
template <class Query>
unsigned inHalves(unsigned valid, Query&& query) {
  return query(0, valid & 0xffu) | query(8, valid >> 8 & 0xffu) << 8;
}

}  // namespace

bool Grid::frustumPacket(bool any, int width, const Ray* rays, const double* tmax, unsigned todo, Hit* hits,
                         unsigned& found, TraversalStats* stats, const RayLanes* packed) const {
  if (!frustumKernel()) return false;
  // A wide packet with its rays in one half walks as a narrow one: the same answers. Given packed,
  // the upper half is read in place (shift).
  if (!(todo >> kPacketSize)) width = std::min(width, int(kPacketSize));
  const int shift = packed && !(todo & ((1u << kPacketSize) - 1)) ? kPacketSize : 0;
  if (shift) {
    todo >>= shift;
    width = kPacketSize;
  }
  const SphereLanes spheres{m_spheres.data(), packed ? nullptr : rays, packed, shift};
  const frustum::View g{{m_bounds.lo.x, m_bounds.lo.y, m_bounds.lo.z},
                        {m_bounds.hi.x, m_bounds.hi.y, m_bounds.hi.z},
                        {m_cellSize.x, m_cellSize.y, m_cellSize.z},
                        {m_invCellSize.x, m_invCellSize.y, m_invCellSize.z},
                        {m_res.nx, m_res.ny, m_res.nz},
                        m_topRefs == 0,
                        m_distance.data(),
                        cellCount(),
                        reinterpret_cast<const frustum::TopCell*>(m_top.data()),
                        m_leafOffsets.data(),
                        m_leafRefs.data(),
                        m_outliers.data(),
                        m_outliers.size(),
                        // No member access through the null data() of a scene without triangles.
                        m_triangles.empty() ? nullptr : &m_triangles.data()->p0.x,
                        {m_boxFrameGrowth.x, m_boxFrameGrowth.y, m_boxFrameGrowth.z},
                        {m_boxStep.x, m_boxStep.y, m_boxStep.z},
                        sphereLane,
                        &spheres,
                        m_spheres.empty() ? nullptr : &m_spheres.data()->center.x,
                        sizeof(Sphere) / sizeof(double)};
  // Read in place where given packed (lanes outside todo hold anything, masked off in the walk);
  // else gathered here, lanes outside todo repeating its first ray.
  const RayLanes* in = packed;
  RayLanes gathered;
  if (!in) {
    const int first = std::countr_zero(todo);
    for (int k = 0; k < width; ++k) {
      const Ray& r = rays[todo >> k & 1 ? k : first];
      for (int x = 0; x < 3; ++x) {
        gathered.o[x][k] = r.origin[x];
        gathered.d[x][k] = r.dir[x];
      }
      gathered.tmax[k] = tmax[todo >> k & 1 ? k : first];
    }
    in = &gathered;
  }
  static_assert(RayLanes::kWidth == frustum::kMaxRays && alignof(RayLanes) == 64 && sizeof(RayLanes::o[0]) % 64 == 0);
  const frustum::Rays lanes{{in->o[0] + shift, in->o[1] + shift, in->o[2] + shift},
                            {in->d[0] + shift, in->d[1] + shift, in->d[2] + shift},
                            in->tmax + shift,
                            todo};
  frustum::Answers out;
  if (!(any ? frustum::occluded(g, width, lanes, out) : frustum::intersect(g, width, lanes, out))) return false;
  // Packed packets are any-hit queries only (occludedLanes): no hits to move with the shift.
  found = out.found << shift;
  if (!any)
    for (unsigned m = found; m; m &= m - 1) {
      const int k = std::countr_zero(m);
      const std::uint32_t ref = out.ref[k];
      hits[k] = Hit{out.t[k],
                    {ref & gridref::kSphereBit ? PrimKind::Sphere : PrimKind::Triangle, ref & gridref::kIndexMask},
                    out.u[k],
                    out.v[k]};
    }
  if (stats) {
    stats->cellsVisited += out.cells;
    stats->primTests += out.tests;
  }
  return true;
}

unsigned Grid::intersect8(const Ray* rays, const double* tmax, unsigned valid, Hit* hits, TraversalStats* stats) const {
  const unsigned todo = validRays(rays, tmax, valid);
  if (!todo) return 0;
  unsigned found = 0;
  if (frustumPacket(false, kPacketSize, rays, tmax, todo, hits, found, stats)) return found;
  const PacketGrid g = packetGrid(m_bounds, m_cellSize, m_invCellSize, m_res, m_distance.data(), m_top.data(),
                                  m_triangles.data(), m_boxFrameGrowth, m_boxStep, rays[std::countr_zero(todo)].dir);
  return packetQuery<NearestVisitor>(
      g, leafView(), m_spheres.data(), m_outliers, m_topRefs == 0, rays, tmax, todo, stats,
      [&](int k) {
        const auto h = intersect(rays[k], tmax[k], stats);
        if (h) hits[k] = *h;
        return h.has_value();
      },
      [&](int k, const NearestVisitor& v) {
        if (v.found) hits[k] = v.best;
        return v.found;
      });
}

unsigned Grid::occluded8(const Ray* rays, const double* tmax, unsigned valid, TraversalStats* stats) const {
  const unsigned todo = validRays(rays, tmax, valid);
  if (!todo) return 0;
  unsigned found = 0;
  if (frustumPacket(true, kPacketSize, rays, tmax, todo, nullptr, found, stats)) return found;
  const PacketGrid g = packetGrid(m_bounds, m_cellSize, m_invCellSize, m_res, m_distance.data(), m_top.data(),
                                  m_triangles.data(), m_boxFrameGrowth, m_boxStep, rays[std::countr_zero(todo)].dir);
  return packetQuery<AnyVisitor>(
      g, leafView(), m_spheres.data(), m_outliers, m_topRefs == 0, rays, tmax, todo, stats,
      [&](int k) { return occluded(rays[k], tmax[k], stats); }, [](int, const AnyVisitor& v) { return v.hit; });
}

unsigned Grid::intersect16(const Ray* rays, const double* tmax, unsigned valid, Hit* hits,
                           TraversalStats* stats) const {
  const unsigned todo = validRays(rays, tmax, valid & 0xffu) | validRays(rays + 8, tmax + 8, valid >> 8 & 0xffu) << 8;
  if (!todo) return 0;
  unsigned found = 0;
  if (frustumPacket(false, kWidePacketSize, rays, tmax, todo, hits, found, stats)) return found;
  return inHalves(todo, [&](int k, unsigned v) { return intersect8(rays + k, tmax + k, v, hits + k, stats); });
}

unsigned Grid::occluded16(const Ray* rays, const double* tmax, unsigned valid, TraversalStats* stats) const {
  const unsigned todo = validRays(rays, tmax, valid & 0xffu) | validRays(rays + 8, tmax + 8, valid >> 8 & 0xffu) << 8;
  if (!todo) return 0;
  unsigned found = 0;
  if (frustumPacket(true, kWidePacketSize, rays, tmax, todo, nullptr, found, stats)) return found;
  return inHalves(todo, [&](int k, unsigned v) { return occluded8(rays + k, tmax + k, v, stats); });
}

unsigned Grid::occludedLanes(const RayLanes& lanes, unsigned valid, TraversalStats* stats) const {
  unsigned todo = 0;
  for (unsigned m = valid & ((1u << kWidePacketSize) - 1); m; m &= m - 1) {
    const int k = std::countr_zero(m);
    todo |= unsigned(validRay(lanes.o[0][k], lanes.o[1][k], lanes.o[2][k], lanes.d[0][k], lanes.d[1][k], lanes.d[2][k],
                              lanes.tmax[k]))
            << k;
  }
  if (!todo) return 0;
  unsigned found = 0;
  if (frustumPacket(true, kWidePacketSize, nullptr, nullptr, todo, nullptr, found, stats, &lanes)) return found;
  Ray rays[kWidePacketSize];
  for (unsigned m = todo; m; m &= m - 1) {
    const int k = std::countr_zero(m);
    rays[k] = rayOf(lanes, k);
  }
  return inHalves(todo, [&](int k, unsigned v) { return occluded8(rays + k, lanes.tmax + k, v, stats); });
}

}  // namespace raygrid
