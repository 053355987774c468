// Small scenes built in code for the renderer's tests: planes, spheres, quads, lights, with
// materials that isolate one shading term at a time so results can be compared with closed forms.
#pragma once

#include <cstring>
#include <string>

#include "raygrid/accel/world.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/render/renderer.h"
#include "raygrid/scene/default_light.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid::test {

// A material with only a diffuse term (no ambient, no specular, no reflection).
inline MaterialDesc diffuseOnly(Color kd) {
  MaterialDesc m;
  m.ambient = {};
  m.diffuse = kd;
  m.specular = {};
  m.shininess = 1;
  return m;
}

inline MaterialDesc mirror(Color ks) {
  MaterialDesc m;
  m.ambient = {};
  m.diffuse = {};
  m.specular = ks;
  m.shininess = 1e6;  // a highlight too narrow to matter
  return m;
}

inline MaterialDesc emissive(Color e) {
  MaterialDesc m;
  m.ambient = {};
  m.diffuse = {};
  m.specular = {};
  m.emissive = e;
  return m;
}

inline LightDesc pointLight(Vec3 p, Color c, double ca = 1, double la = 0, double qa = 0) {
  LightDesc l;
  l.kind = LightKind::Point;
  l.position = p;
  l.diffuse = c;
  l.specular = c;
  l.constantAtten = ca;
  l.linearAtten = la;
  l.quadraticAtten = qa;
  return l;
}

inline void addQuad(SceneDesc& s, Vec3 a, Vec3 b, Vec3 c, Vec3 d, int material) {
  TriangleDesc t1, t2;
  t1.v[0].position = a;
  t1.v[1].position = b;
  t1.v[2].position = c;
  t2.v[0].position = a;
  t2.v[1].position = c;
  t2.v[2].position = d;
  t1.v[0].uv = {0, 0};
  t1.v[1].uv = {1, 0};
  t1.v[2].uv = {1, 1};
  t2.v[0].uv = {0, 0};
  t2.v[1].uv = {1, 1};
  t2.v[2].uv = {0, 1};
  t1.hasUv = t2.hasUv = true;
  t1.material = t2.material = material;
  s.triangles.push_back(t1);
  s.triangles.push_back(t2);
}

inline void addSphere(SceneDesc& s, Vec3 center, double radius, int material) {
  SphereDesc sp;
  sp.center = center;
  sp.radius = radius;
  sp.material = material;
  s.spheres.push_back(sp);
}

// A closed box of 12 triangles (addQuad's, with their texture coordinates) from lo to hi.
inline void addBox(SceneDesc& s, Vec3 lo, Vec3 hi, int material) {
  const auto at = [&](int i) { return Vec3{i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z}; };
  addQuad(s, at(0), at(1), at(3), at(2), material);
  addQuad(s, at(4), at(6), at(7), at(5), material);
  addQuad(s, at(0), at(4), at(5), at(1), material);
  addQuad(s, at(2), at(3), at(7), at(6), material);
  addQuad(s, at(0), at(2), at(6), at(4), material);
  addQuad(s, at(1), at(5), at(7), at(3), material);
}

inline CameraDesc lookAt(Vec3 eye, Vec3 target, double halfAngle, Vec3 up = {0, 1, 0}) {
  CameraDesc c;
  c.eye = eye;
  c.dir = normalize(target - eye);
  c.up = up;
  c.halfAngle = halfAngle;
  return c;
}

inline Image renderImage(const World& w, const CameraDesc& cam, RenderSettings s) {
  Renderer r(w, s);
  r.render(Camera(cam, s.width, s.height));
  return r.snapshot();
}

// A scene file (lit as `render` lights it) rendered whole with these settings, from its camera.
struct RenderedFile {
  Image image;
  RenderStats stats;
  RenderProgress progress;
};
inline RenderedFile renderFile(const std::string& path, const RenderSettings& s) {
  SceneDesc desc = loadScene(path);
  addDefaultLight(desc);
  const World world = World::build(desc);
  Renderer r(world, s);
  r.render(Camera(desc.hasCamera ? desc.camera : frameBox(world.bounds()), s.width, s.height));
  return {r.snapshot(), r.stats(), r.progress()};
}
inline std::string defaultScenePath() { return std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray"; }

// Bit for bit, not within a tolerance.
inline bool sameBytes(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(Color)) == 0;
}

}  // namespace raygrid::test
