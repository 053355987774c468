// World: the scene laid out for intersection — triangles and spheres in flat arrays under a
// uniform Grid, planes in a short list beside it, and read-only lights, materials, textures.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "raygrid/accel/grid/grid.h"
#include "raygrid/accel/traversal_stats.h"
#include "raygrid/geometry/plane.h"
#include "raygrid/geometry/sphere.h"
#include "raygrid/geometry/triangle.h"
#include "raygrid/scene/bulk_allocator.h"
#include "raygrid/scene/mip_map.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

struct RayLanes;

// What shading needs at the nearest hit, derived once from a Hit.
struct SurfacePoint {
  Vec3 p;   // on the surface (reconstructed, not origin + t·dir)
  Vec3 ng;  // geometric normal, unit, in the primitive's own orientation
  Vec3 ns;  // shading normal, unit, on the same side as ng
  Vec2 uv;  // texture coordinates
  bool hasUv = false;
  int material = 0;        // index into World::materials() (never -1)
  double offsetScale = 0;  // magnitude of the primitive's coordinates, for ray offsets
  double uvPerUnit = 0;    // texture coordinates per world unit here (isotropic): sizes filtered lookups
};

// Per-triangle data needed only for shading, kept apart from the hot intersection data. Vertex
// normals and texture coordinates sit in arrays of their own that stay empty when no triangle of
// the scene has any: flat, untextured meshes then cost 16 bytes here instead of 136.
struct TriangleShading {
  double offsetScale = 0;
  int material = 0;
  bool hasUv = false;    // texture coordinates were given (the scene's flag)
  bool normals = false;  // World's normal array holds this triangle's; otherwise the face normal
  bool uvs = false;      // World's coordinate array holds this triangle's; otherwise all +0
};

// Per sphere or cone, what shading needs that is the same at every point of it.
struct SphereShading {
  double offsetScale = 0;  // SurfacePoint::offsetScale
  double uvPerUnit = 0;    // SurfacePoint::uvPerUnit
};

// What a shadow ray meets on (0, tmax), for lights behind glass: Clear (nothing), Opaque (at
// least one surface that does not transmit, so the light is blocked), or Transmissive (only
// surfaces that transmit: the caller attenuates by walking them alone, World::intersectTransmissive).
enum class ShadowOcclusion : std::uint8_t { Clear, Opaque, Transmissive };

// Move-only: the grid refers into the primitive arrays, which a move keeps in place.
class World {
 public:
  World() = default;
  World(World&&) = default;
  World& operator=(World&&) = default;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Builds from a scene. Throws std::runtime_error (clear message) if the requested grid
  // would exceed settings.memoryLimitBytes.
  static World build(const SceneDesc& desc, const GridSettings& settings = {});
  // Rebuilds only the grids, the scene's and opaqueGrid (the viewer's G key); the same errors
  // as build.
  void rebuildGrid(const GridSettings& settings);

  [[nodiscard]] std::optional<Hit> intersect(const Ray& r, double tmax, TraversalStats* stats = nullptr) const;
  [[nodiscard]] bool occluded(const Ray& r, double tmax, TraversalStats* stats = nullptr) const;
  // Any-hit walks only: one over the opaque primitives (in a scene with transmissive materials a
  // grid of their own, opaqueGrid), which ends the answer at the first it meets; when it meets
  // none, the transmissive primitives (usually a handful, tested one by one; more get a grid of
  // their own). docs/rendering.md, "Shading", says where this differs from walking every hit
  // nearest first from origins offset at each glass surface.
  [[nodiscard]] ShadowOcclusion shadowOcclusion(const Ray& r, double tmax, TraversalStats* stats = nullptr) const;
  // shadowOcclusion for up to Grid::kPacketSize (kWidePacketSize) rays, bit k of `valid`, into
  // out[k], the same answer ray by ray: one occluded8 (occluded16) walk over the opaque
  // primitives, then the transmissive test for the rays it left.
  void shadowOcclusion8(const Ray* rays, const double* tmax, unsigned valid, ShadowOcclusion* out,
                        TraversalStats* stats = nullptr) const;
  void shadowOcclusion16(const Ray* rays, const double* tmax, unsigned valid, ShadowOcclusion* out,
                         TraversalStats* stats = nullptr) const;
  // shadowOcclusion's first walk alone, for a caller that walks the glass itself (roundGlass()):
  // whether an opaque primitive lies on (0, tmax).
  [[nodiscard]] bool occludedOpaque(const Ray& r, double tmax, TraversalStats* stats = nullptr) const;
  // Whether a transmissive triangle, sphere or plane is hit with t in (0, tmax).
  [[nodiscard]] bool crossesTransmissive(const Ray& r, double tmax, TraversalStats* stats = nullptr) const;
  // The nearest transmissive triangle, sphere or plane with t in (0, tmax), the Hit intersect
  // would give if nothing else were in the scene (indices into triangles(), spheres(), planes()).
  [[nodiscard]] std::optional<Hit> intersectTransmissive(const Ray& r, double tmax,
                                                         TraversalStats* stats = nullptr) const;
  // Up to Grid::kPacketSize rays at once (bit k of `valid`: ray k is one), answered exactly as
  // intersect and occluded answer each: the mask of the rays hit (occluded), hits[k] for those.
  unsigned intersect8(const Ray* rays, const double* tmax, unsigned valid, Hit* hits,
                      TraversalStats* stats = nullptr) const;
  unsigned occluded8(const Ray* rays, const double* tmax, unsigned valid, TraversalStats* stats = nullptr) const;
  // The same for up to Grid::kWidePacketSize rays (a 4×4 block of pixels).
  unsigned intersect16(const Ray* rays, const double* tmax, unsigned valid, Hit* hits,
                       TraversalStats* stats = nullptr) const;
  unsigned occluded16(const Ray* rays, const double* tmax, unsigned valid, TraversalStats* stats = nullptr) const;
  // occluded16, shadowOcclusion16 and the packet form of occludedOpaque for up to 16 rays given
  // coordinate by coordinate (Grid::occludedLanes' layout: ray k in lane k where bit k of `valid`
  // is set, other lanes holding anything; lanes 0–7 written whenever 8–15 hold a ray), read in
  // place: the same answers ray by ray.
  unsigned occludedLanes(const RayLanes& rays, unsigned valid, TraversalStats* stats = nullptr) const;
  void shadowOcclusionLanes(const RayLanes& rays, unsigned valid, ShadowOcclusion* out,
                            TraversalStats* stats = nullptr) const;
  unsigned occludedOpaqueLanes(const RayLanes& rays, unsigned valid, TraversalStats* stats = nullptr) const;
  // Independent oracle: every primitive tested, no acceleration.
  [[nodiscard]] std::optional<Hit> intersectBruteForce(const Ray& r, double tmax) const;

  // WhenTextured leaves a sphere's, cone's or plane's coordinates out (hasUv false) unless its
  // material has a texture: they cost an atan2 and an asin, and nothing else reads them; likewise
  // a triangle's uvPerUnit (0 then).
  // WhenTexturedUnfiltered: as WhenTextured, and a triangle's uvPerUnit left 0 even where
  // textured, for lookups that never read it (bilinear: no footprint).
  enum class SurfaceUv : std::uint8_t { Always, WhenTextured, WhenTexturedUnfiltered };
  SurfacePoint surface(const Ray& r, const Hit& h, SurfaceUv uvs = SurfaceUv::Always) const;

  const Grid& grid() const { return m_grid; }
  // The grid shadowOcclusion walks first: over the opaque triangles and spheres alone where some
  // transmit, else grid() itself. opaqueGridBytes: what it and its copies of the primitives add.
  const Grid& opaqueGrid() const { return m_opaqueIsWhole ? m_grid : m_opaqueGrid; }
  std::size_t opaqueGridBytes() const;
  // Everything shadow rays keep beside grid() where something transmits: opaqueGridBytes() and
  // the transmissive primitives' copies, indices and grid. 0 when nothing transmits.
  std::size_t shadowGridsBytes() const;
  std::span<const Triangle> triangles() const { return m_triangles; }
  std::span<const Sphere> spheres() const { return m_spheres; }
  std::span<const Plane> planes() const { return m_planes; }
  const std::vector<MaterialDesc>& materials() const { return m_materials; }
  const std::vector<TextureDesc>& textures() const { return m_textures; }
  const std::vector<MipMap>& mipMaps() const { return m_mipMaps; }  // one per texture
  const std::vector<LightDesc>& lights() const { return m_lights; }
  Color background() const { return m_background; }
  Color ambient() const { return m_ambient; }
  // Box of triangles and spheres (planes excluded); empty when there are none.
  Box bounds() const { return m_bounds; }
  bool anyTransmissive() const { return m_anyTransmissive; }
  // The transmissive primitives when they are a few round spheres and nothing else (no glass
  // triangles, planes, ellipsoids or cones; none with a grid of their own), in the order
  // intersectTransmissive tests them: what a shadow ray's crossing walk in lanes reads of each
  // (shape_lanes.h, crossGlassSpheres). Empty otherwise.
  struct RoundGlass {
    Vec3 centre;
    double radius = 0;
    double offsetScale = 0;
    int material = 0;
  };
  const std::vector<RoundGlass>& roundGlass() const { return m_roundGlass; }
  // Primitives one intersectTransmissive call tests (its TraversalStats::primTests).
  std::size_t transmissiveTestsPerWalk() const {
    return m_transmissiveTriangles.size() + m_transmissiveSpheres.size() + m_transmissivePlanes.size();
  }
  std::size_t geometryBytes() const;

 private:
  void buildShadowGrids(const GridSettings& settings);
  bool textured(int material) const;
  // crossesTransmissive for the rays of `todo` (up to 16) that no opaque surface blocks: the
  // mask of those that meet a transmissive one.
  unsigned crossesTransmissive(const RayLanes& rays, unsigned todo, TraversalStats* stats) const;

  template <class T>
  using Bulk = std::vector<T, BulkAllocator<T>>;

  Bulk<Triangle> m_triangles;
  Bulk<TriangleShading> m_triangleShading;
  // Indexed like m_triangles but written only where TriangleShading says so (elsewhere never
  // read); empty when no triangle needs them. Normals are unit, the face normal where a vertex
  // of a triangle with normals has none.
  Bulk<std::array<Vec3, 3>> m_triangleNormals;
  Bulk<std::array<Vec2, 3>> m_triangleUvs;
  Bulk<Sphere> m_spheres;
  Bulk<int> m_sphereMaterial;
  Bulk<SphereShading> m_sphereShading;
  std::vector<Plane> m_planes;
  std::vector<int> m_planeMaterial;
  std::vector<Frame> m_planeFrames;       // Plane::frame(), found once: a textured plane's coordinates
  std::vector<MaterialDesc> m_materials;  // the scene's, then the default material last
  std::vector<TextureDesc> m_textures;
  std::vector<MipMap> m_mipMaps;
  std::vector<LightDesc> m_lights;
  Color m_background, m_ambient;
  Box m_bounds;
  bool m_anyTransmissive = false;
  Grid m_grid;
  // Shadow rays' split of the scene. Copies of the opaque triangles and spheres under a grid of
  // their own, the first walk of shadowOcclusion: empty, and m_opaqueIsWhole, when none transmits
  // (m_grid serves). Copies of the transmissive ones with their indices in m_triangles and
  // m_spheres, under a grid of their own when more than a few (else it stays unbuilt). The planes
  // are split likewise, each list in the planes' order.
  Bulk<Triangle> m_opaqueTriangles;
  Bulk<Sphere> m_opaqueSpheres;
  Grid m_opaqueGrid;
  bool m_opaqueIsWhole = true;
  Bulk<Triangle> m_transmissiveTriangles;
  Bulk<Sphere> m_transmissiveSpheres;
  std::vector<std::uint32_t> m_transmissiveTriangleIndex, m_transmissiveSphereIndex;
  bool m_transmissiveGridBuilt = false;
  Grid m_transmissiveGrid;
  std::vector<Plane> m_opaquePlanes, m_transmissivePlanes;
  std::vector<std::uint32_t> m_transmissivePlaneIndex;
  std::vector<RoundGlass> m_roundGlass;
};

}  // namespace raygrid
