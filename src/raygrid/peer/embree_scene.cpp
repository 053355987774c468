// Embree 3 scene built from a World: triangles and spheres natively, ellipsoids, open cones and planes as
// user geometry that calls raygrid's own double-precision tests.
#include "raygrid/peer/embree_scene.h"

#ifdef RAYGRID_HAVE_EMBREE

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace raygrid {

namespace {

// Planes have no bounds; Embree needs finite ones. 1e15 keeps box areas (1e30) finite in float.
constexpr float kPlaneExtent = 1e15f;

// User data of one user geometry: the World's arrays and the primID -> index map.
struct UserGeometry {
  const World* world = nullptr;
  PrimKind kind = PrimKind::Sphere;
  const std::uint32_t* index = nullptr;
};

void throwIfError(RTCDevice device, const char* what) {
  const RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE) throw std::runtime_error(fmt::format("embree: {} failed (error {})", what, int(e)));
}

void userBounds(const RTCBoundsFunctionArguments* args) {
  const auto* g = static_cast<const UserGeometry*>(args->geometryUserPtr);
  const std::uint32_t i = g->index[args->primID];
  RTCBounds& b = *args->bounds_o;
  if (g->kind == PrimKind::Sphere) {
    const Box box = g->world->spheres()[i].bounds();
    // Rounded outwards by a float ulp so that the float box surely contains the double one.
    b.lower_x = std::nextafter(float(box.lo.x), -kPlaneExtent);
    b.lower_y = std::nextafter(float(box.lo.y), -kPlaneExtent);
    b.lower_z = std::nextafter(float(box.lo.z), -kPlaneExtent);
    b.upper_x = std::nextafter(float(box.hi.x), kPlaneExtent);
    b.upper_y = std::nextafter(float(box.hi.y), kPlaneExtent);
    b.upper_z = std::nextafter(float(box.hi.z), kPlaneExtent);
    return;
  }
  const Plane& p = g->world->planes()[i];
  float lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = -kPlaneExtent;
    hi[a] = kPlaneExtent;
    // An axis-aligned plane is flat along its normal: a thin box, not a huge cube.
    if (std::abs(p.normal[a]) == 1.0) {
      lo[a] = std::nextafter(float(p.point[a]), -kPlaneExtent);
      hi[a] = std::nextafter(float(p.point[a]), kPlaneExtent);
    }
  }
  b.lower_x = lo[0], b.lower_y = lo[1], b.lower_z = lo[2];
  b.upper_x = hi[0], b.upper_y = hi[1], b.upper_z = hi[2];
}

// The ray i of an N-wide packet as a raygrid ray in double.
Ray rayOf(RTCRayN* ray, unsigned n, unsigned i) {
  return Ray{{RTCRayN_org_x(ray, n, i), RTCRayN_org_y(ray, n, i), RTCRayN_org_z(ray, n, i)},
             {RTCRayN_dir_x(ray, n, i), RTCRayN_dir_y(ray, n, i), RTCRayN_dir_z(ray, n, i)}};
}

bool userHit(const UserGeometry& g, std::uint32_t primId, const Ray& r, double tnear, double tfar, double& t) {
  const std::uint32_t i = g.index[primId];
  if (g.kind == PrimKind::Sphere) return intersectSphere(g.world->spheres()[i], r, tnear, tfar, t);
  return intersectPlane(g.world->planes()[i], r, tnear, tfar, t);
}

void userIntersect(const RTCIntersectFunctionNArguments* args) {
  const auto& g = *static_cast<const UserGeometry*>(args->geometryUserPtr);
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  for (unsigned k = 0; k < args->N; ++k) {
    if (!args->valid[k]) continue;
    const Ray r = rayOf(ray, args->N, k);
    const float tnear = RTCRayN_tnear(ray, args->N, k), tfar = RTCRayN_tfar(ray, args->N, k);
    double t;
    if (!userHit(g, args->primID, r, tnear, tfar, t)) continue;
    const float tf = float(t);
    if (!(tf > tnear && tf < tfar)) continue;  // rounding to float may push it out
    RTCRayN_tfar(ray, args->N, k) = tf;
    RTCHitN_Ng_x(hit, args->N, k) = 0;
    RTCHitN_Ng_y(hit, args->N, k) = 0;
    RTCHitN_Ng_z(hit, args->N, k) = 1;
    RTCHitN_u(hit, args->N, k) = 0;
    RTCHitN_v(hit, args->N, k) = 0;
    RTCHitN_primID(hit, args->N, k) = args->primID;
    RTCHitN_geomID(hit, args->N, k) = args->geomID;
    RTCHitN_instID(hit, args->N, k, 0) = args->context->instID[0];
  }
}

void userOccluded(const RTCOccludedFunctionNArguments* args) {
  const auto& g = *static_cast<const UserGeometry*>(args->geometryUserPtr);
  for (unsigned k = 0; k < args->N; ++k) {
    if (!args->valid[k]) continue;
    const Ray r = rayOf(args->ray, args->N, k);
    double t;
    if (userHit(g, args->primID, r, RTCRayN_tnear(args->ray, args->N, k), RTCRayN_tfar(args->ray, args->N, k), t))
      RTCRayN_tfar(args->ray, args->N, k) = -std::numeric_limits<float>::infinity();  // Embree's "occluded"
  }
}

}  // namespace

// Storage for user-geometry data, which must stay in place while the scene lives.
struct EmbreeUserStore {
  std::vector<UserGeometry> geometries;
};

std::string EmbreeKernels::name() const {
  return native16 ? "AVX-512" : native8 ? "AVX/AVX2" : native4 ? "SSE" : "scalar";
}

bool EmbreeScene::memoryMonitor(void* self, ssize_t bytes, bool /*post*/) {
  auto* scene = static_cast<EmbreeScene*>(self);
  const std::int64_t now = scene->m_bytes.fetch_add(std::int64_t(bytes), std::memory_order_relaxed) + bytes;
  std::int64_t peak = scene->m_peak.load(std::memory_order_relaxed);
  while (now > peak && !scene->m_peak.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {
  }
  return true;
}

EmbreeKernels EmbreeScene::kernels() const {
  EmbreeKernels k;
  k.native4 = rtcGetDeviceProperty(m_device, RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED) != 0;
  k.native8 = rtcGetDeviceProperty(m_device, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED) != 0;
  k.native16 = rtcGetDeviceProperty(m_device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) != 0;
  return k;
}

unsigned EmbreeScene::attach(RTCGeometry g, PrimKind kind, std::vector<std::uint32_t> index) {
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(m_scene, g);
  rtcReleaseGeometry(g);
  throwIfError(m_device, "attaching a geometry");
  if (m_maps.size() <= id) m_maps.resize(id + 1);
  m_maps[id] = GeometryMap{id, kind, std::move(index)};
  return id;
}

EmbreeScene::EmbreeScene(const World& world, const std::string& isa, int threads)
    : m_world(&world), m_isa(isa.empty() ? "default" : isa) {
  const auto start = std::chrono::steady_clock::now();
  std::string config = isa.empty() ? "" : "isa=" + isa;
  if (threads > 0) config += fmt::format("{}threads={}", config.empty() ? "" : ",", threads);
  m_device = rtcNewDevice(config.empty() ? nullptr : config.c_str());
  if (!m_device)
    throw std::runtime_error(
        fmt::format("embree: rtcNewDevice(\"{}\") failed (error {})", config, int(rtcGetDeviceError(nullptr))));
  rtcSetDeviceMemoryMonitorFunction(m_device, &EmbreeScene::memoryMonitor, this);
  buildScene();
  m_buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double EmbreeScene::rebuild() {
  rtcReleaseScene(m_scene);
  m_scene = nullptr;
  buildScene();
  return m_commitSeconds;
}

void EmbreeScene::buildScene() {
  const World& world = *m_world;
  m_maps.clear();
  m_layout = EmbreeLayout{};
  m_scene = rtcNewScene(m_device);
  throwIfError(m_device, "rtcNewScene");

  const auto tris = world.triangles();
  if (!tris.empty()) {
    RTCGeometry g = rtcNewGeometry(m_device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * tris.size()));
    auto* ix = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), tris.size()));
    throwIfError(m_device, "allocating triangle buffers");
    for (std::size_t i = 0; i < tris.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const Vec3 p = tris[i].vertex(k);
        v[9 * i + 3 * k + 0] = float(p.x);
        v[9 * i + 3 * k + 1] = float(p.y);
        v[9 * i + 3 * k + 2] = float(p.z);
        ix[3 * i + k] = unsigned(3 * i + k);
      }
    attach(g, PrimKind::Triangle, {});
    m_layout.triangles = tris.size();
  }

  const auto spheres = world.spheres();
  const bool nativePoints = rtcGetDeviceProperty(m_device, RTC_DEVICE_PROPERTY_POINT_GEOMETRY_SUPPORTED) != 0;
  std::vector<std::uint32_t> round, user;
  for (std::uint32_t i = 0; i < spheres.size(); ++i)
    (spheres[i].ellipsoid || spheres[i].cone || !nativePoints ? user : round).push_back(i);
  if (!round.empty()) {
    RTCGeometry g = rtcNewGeometry(m_device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), round.size()));
    throwIfError(m_device, "allocating sphere buffers");
    for (std::size_t k = 0; k < round.size(); ++k) {
      const Sphere& s = spheres[round[k]];
      v[4 * k + 0] = float(s.center.x);
      v[4 * k + 1] = float(s.center.y);
      v[4 * k + 2] = float(s.center.z);
      v[4 * k + 3] = float(s.radius);
    }
    m_layout.spheres = round.size();
    attach(g, PrimKind::Sphere, std::move(round));
  }

  m_user = std::make_unique<EmbreeUserStore>();
  m_user->geometries.reserve(2);
  auto addUser = [&](PrimKind kind, std::vector<std::uint32_t> index) {
    RTCGeometry g = rtcNewGeometry(m_device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, unsigned(index.size()));
    const unsigned id = attach(g, kind, std::move(index));
    m_user->geometries.push_back(UserGeometry{&world, kind, m_maps[id].index.data()});
    RTCGeometry attached = rtcGetGeometry(m_scene, id);
    rtcSetGeometryUserData(attached, &m_user->geometries.back());
    rtcSetGeometryBoundsFunction(attached, userBounds, nullptr);
    rtcSetGeometryIntersectFunction(attached, userIntersect);
    rtcSetGeometryOccludedFunction(attached, userOccluded);
    rtcCommitGeometry(attached);
    throwIfError(m_device, "creating user geometry");
  };
  if (!user.empty()) {
    m_layout.ellipsoids = user.size();
    addUser(PrimKind::Sphere, std::move(user));
  }
  if (!world.planes().empty()) {
    std::vector<std::uint32_t> index(world.planes().size());
    for (std::uint32_t i = 0; i < index.size(); ++i) index[i] = i;
    m_layout.planes = index.size();
    addUser(PrimKind::Plane, std::move(index));
  }

  const auto commitStart = std::chrono::steady_clock::now();
  rtcCommitScene(m_scene);
  m_commitSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - commitStart).count();
  throwIfError(m_device, "rtcCommitScene");
  m_layout.note = fmt::format(
      "embree: {} triangles (float), {} spheres as {}, {} ellipsoids and open cones as user geometry (raygrid's double "
      "test), "
      "{} planes as user geometry (raygrid's test, bounds +-1e15)",
      m_layout.triangles, nativePoints ? m_layout.spheres : m_layout.ellipsoids,
      nativePoints ? "RTC_GEOMETRY_TYPE_SPHERE_POINT (float)" : "user geometry", nativePoints ? m_layout.ellipsoids : 0,
      m_layout.planes);
}

EmbreeScene::~EmbreeScene() {
  if (m_scene) rtcReleaseScene(m_scene);
  if (m_device) rtcReleaseDevice(m_device);
}

Hit EmbreeScene::decode(const RTCRayHit& rh) const {
  const GeometryMap& m = m_maps[rh.hit.geomID];
  const std::uint32_t index = m.index.empty() ? rh.hit.primID : m.index[rh.hit.primID];
  return Hit{double(rh.ray.tfar), {m.kind, index}, double(rh.hit.u), double(rh.hit.v)};
}

std::optional<Hit> EmbreeScene::intersect(const Ray& r, double tmax, double tnear) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh = toEmbreeRay(r, tmax, tnear);
  rtcIntersect1(m_scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return decode(rh);
}

bool EmbreeScene::occluded(const Ray& r, double tmax, double tnear) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh = toEmbreeRay(r, tmax, tnear);
  rtcOccluded1(m_scene, &context, &rh.ray);
  return rh.ray.tfar < 0;
}

}  // namespace raygrid

#endif  // RAYGRID_HAVE_EMBREE
