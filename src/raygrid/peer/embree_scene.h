// Embree 3 holding exactly a World's geometry: the peer that `raygrid bench` times raygrid
// against and the oracle the Embree tests compare World::intersect with. Only with RAYGRID_HAVE_EMBREE,
// which linking the raygrid_embree_peer library defines (src/raygrid/CMakeLists.txt).
#pragma once

#ifdef RAYGRID_HAVE_EMBREE

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <sys/types.h>

#include <embree3/rtcore.h>

#include "raygrid/accel/world.h"

namespace raygrid {

struct EmbreeUserStore;

// How the World's primitives were handed to Embree; the bench prints it beside the numbers.
struct EmbreeLayout {
  std::size_t triangles = 0;   // RTC_GEOMETRY_TYPE_TRIANGLE, float vertices
  std::size_t spheres = 0;     // RTC_GEOMETRY_TYPE_SPHERE_POINT (or user geometry, see note)
  std::size_t ellipsoids = 0;  // ellipsoids and open cones: user geometry calling raygrid's intersectSphere in double
  std::size_t planes = 0;      // user geometry calling raygrid's intersectPlane, huge finite bounds
  std::string note;            // one line for the bench report
};

// What rtcGetDeviceProperty says of a device's kernels: the ray packet widths it runs natively.
// Embree reports no ISA by name; 16-wide packets are compiled only for AVX-512, 8-wide for AVX
// and AVX2, 4-wide for SSE.
struct EmbreeKernels {
  bool native4 = false, native8 = false, native16 = false;
  std::string name() const;  // "AVX-512", "AVX/AVX2", "SSE" or "scalar"
};

// Non-copyable owner of one RTCDevice and one committed RTCScene. Queries are const and
// thread-safe (Embree's contract for committed scenes). The World must outlive this object:
// user geometry for ellipsoids and planes reads the World's arrays.
class EmbreeScene {
 public:
  // Builds and commits the scene on a device made with `isa` as its config ("avx2" gives
  // "isa=avx2"; empty lets Embree pick the widest ISA the processor has) and `threads` build
  // threads (0: Embree's default, every core); throws std::runtime_error with Embree's message
  // on failure.
  explicit EmbreeScene(const World& world, const std::string& isa = "", int threads = 0);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Nearest hit with t in (tnear, tmax), reported in raygrid's terms (kind and index into the
  // World's arrays; u, v are Embree's barycentrics, which match Möller–Trumbore's).
  [[nodiscard]] std::optional<Hit> intersect(const Ray& r, double tmax, double tnear = 0) const;
  [[nodiscard]] bool occluded(const Ray& r, double tmax, double tnear = 0) const;

  // The raw form the bench times: the caller fills RTCRayHit once and Embree does the rest.
  RTCScene handle() const { return m_scene; }
  // Decodes a hit Embree wrote into rh (geomID != RTC_INVALID_GEOMETRY_ID).
  Hit decode(const RTCRayHit& rh) const;

  const EmbreeLayout& layout() const { return m_layout; }
  // "default" or the isa asked for, and what the device then runs.
  const std::string& isa() const { return m_isa; }
  EmbreeKernels kernels() const;
  // Wall time of the first build: device, geometry buffers and rtcCommitScene.
  double buildSeconds() const { return m_buildSeconds; }
  // Wall time of the last rtcCommitScene alone (Embree's own threads, every core).
  double commitSeconds() const { return m_commitSeconds; }
  // Builds the scene anew (a new RTCScene, the old one released first) and returns the time of
  // its rtcCommitScene, so that the commit can be timed more than once.
  double rebuild();
  // Bytes Embree reported through its memory monitor after the commit (BVH plus its copies
  // of the geometry buffers), and the most it held at any moment of any build.
  std::size_t memoryBytes() const { return std::size_t(std::max<std::int64_t>(0, m_bytes.load())); }
  std::size_t peakMemoryBytes() const { return std::size_t(std::max<std::int64_t>(0, m_peak.load())); }

  static bool memoryMonitor(void* self, ssize_t bytes, bool post);

 private:
  struct GeometryMap {
    unsigned geomId = RTC_INVALID_GEOMETRY_ID;
    PrimKind kind = PrimKind::Triangle;
    std::vector<std::uint32_t> index;  // Embree primID -> World index; empty means identity
  };

  unsigned attach(RTCGeometry g, PrimKind kind, std::vector<std::uint32_t> index);
  void buildScene();

  const World* m_world = nullptr;
  RTCDevice m_device = nullptr;
  RTCScene m_scene = nullptr;
  std::vector<GeometryMap> m_maps;  // indexed by geomID
  std::unique_ptr<EmbreeUserStore> m_user;
  EmbreeLayout m_layout;
  std::string m_isa;
  double m_buildSeconds = 0, m_commitSeconds = 0;
  std::atomic<std::int64_t> m_bytes{0}, m_peak{0};
};

// Fills an RTCRayHit from a raygrid ray (converted to float) for rtcIntersect1 / rtcOccluded1.
inline RTCRayHit toEmbreeRay(const Ray& r, double tmax, double tnear) {
  RTCRayHit rh;
  rh.ray.org_x = float(r.origin.x);
  rh.ray.org_y = float(r.origin.y);
  rh.ray.org_z = float(r.origin.z);
  rh.ray.dir_x = float(r.dir.x);
  rh.ray.dir_y = float(r.dir.y);
  rh.ray.dir_z = float(r.dir.z);
  rh.ray.tnear = float(tnear);
  rh.ray.tfar =
      tmax >= double(std::numeric_limits<float>::max()) ? std::numeric_limits<float>::infinity() : float(tmax);
  rh.ray.time = 0;
  rh.ray.mask = 0xffffffffu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

// Puts a raygrid ray into lane k of an 8- or 16-ray packet (RTCRayHit8, RTCRayHit16) for
// rtcIntersect8/16 and rtcOccluded8/16, as toEmbreeRay fills a single one.
template <class RayHitN>
void setEmbreeLane(RayHitN& rh, int k, const Ray& r, double tmax, double tnear) {
  const RTCRayHit one = toEmbreeRay(r, tmax, tnear);
  rh.ray.org_x[k] = one.ray.org_x;
  rh.ray.org_y[k] = one.ray.org_y;
  rh.ray.org_z[k] = one.ray.org_z;
  rh.ray.dir_x[k] = one.ray.dir_x;
  rh.ray.dir_y[k] = one.ray.dir_y;
  rh.ray.dir_z[k] = one.ray.dir_z;
  rh.ray.tnear[k] = one.ray.tnear;
  rh.ray.tfar[k] = one.ray.tfar;
  rh.ray.time[k] = one.ray.time;
  rh.ray.mask[k] = one.ray.mask;
  rh.ray.id[k] = one.ray.id;
  rh.ray.flags[k] = one.ray.flags;
  rh.hit.geomID[k] = one.hit.geomID;
  rh.hit.primID[k] = one.hit.primID;
  rh.hit.instID[0][k] = one.hit.instID[0];
}

}  // namespace raygrid

#endif  // RAYGRID_HAVE_EMBREE
