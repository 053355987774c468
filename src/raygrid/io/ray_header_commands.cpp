// The .ray header commands: camera, background, ambient, counts, lights, textures, materials,
// vertices and sub-scene files. Part of RayFileParser (ray_file_parser.h).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <new>
#include <numbers>

#include "raygrid/io/file_access.h"
#include "raygrid/io/image_io.h"
#include "raygrid/io/ray_file_parser.h"

namespace raygrid {
namespace {

namespace fs = std::filesystem;

Vec3 vec(const std::vector<double>& v, std::size_t i) { return {v[i], v[i + 1], v[i + 2]}; }

// The colour block that opens every light command: one colour for diffuse and specular (the
// classic form, `shortCount` numbers in all) or separate ambient, diffuse and specular colours
// (the later-JHU form, six more). A trailing radius may follow either when `radius` is set.
// Returns the index of the first number after the colours, or 0 when the count fits neither.
std::size_t readLightColours(const std::vector<double>& v, std::size_t shortCount, bool radius, LightDesc& light) {
  const std::size_t extra = radius ? 1 : 0;
  if (v.size() == shortCount || v.size() == shortCount + extra) {
    light.diffuse = light.specular = vec(v, 0);
    return 3;
  }
  if (v.size() == shortCount + 6 || v.size() == shortCount + 6 + extra) {
    light.ambient = vec(v, 0);
    light.diffuse = vec(v, 3);
    light.specular = vec(v, 6);
    return 9;
  }
  return 0;
}

std::string where(const SourceLocation& at) { return fmt::format("{}:{}", at.file, at.line); }

std::string materialName(std::string_view token) {
  if (token.size() >= 2 && token.front() == '!' && token.back() == '!')
    return std::string(token.substr(1, token.size() - 2));
  return std::string(token);
}

}  // namespace

void RayFileParser::onCamera(const RayCommand& cmd) {
  const auto& v = numbers(cmd);
  if (v.size() != 10 && v.size() != 12)
    failCount(cmd, "10 numbers (px py pz dx dy dz ux uy uz ha), or 12 with a lens (... ha radius focus)");
  const RayToken& kw = keywordOf(cmd);
  if (!m_topLevel) {
    warn(kw, "ignored in an included file (only the top file's camera counts)");
    return;
  }
  if (m_cameraAt) {
    warn(kw, fmt::format("ignored: the first camera, at {}, wins", where(*m_cameraAt)));
    return;
  }
  const Vec3 dir = vec(v, 3), up = vec(v, 6);
  if (lengthSquared(dir) == 0) fail(kw, "the view direction is zero");
  if (lengthSquared(up) == 0) fail(kw, "the up vector is zero");
  if (length(cross(normalize(dir), normalize(up))) < 1e-9) fail(kw, "the up vector is parallel to the view direction");
  if (v[9] <= 0) fail(kw, fmt::format("the angle ha must be positive (radians), got {}", v[9]));
  m_scene.hasCamera = true;
  m_scene.camera.eye = vec(v, 0);
  m_scene.camera.dir = normalize(dir);
  m_scene.camera.up = normalize(up);
  if (v.size() == 12) {  // the thin-lens extension: lens radius and focus distance
    if (v[10] < 0) fail(kw, fmt::format("the lens radius must not be negative, got {}", v[10]));
    if (v[11] <= 0) fail(kw, fmt::format("the focus distance must be positive, got {}", v[11]));
    m_scene.camera.lensRadius = v[10];
    m_scene.camera.focusDistance = v[11];
  }
  m_cameraAt = locate(kw);
  // A guessed dialect may still be settled by an included file: the angle is read then. The
  // lexer keeps only the current command, so what that needs is kept here.
  m_cameraKeyword = kw;
  m_cameraHa = v[9];
  if (!m_dialectGuessed) setCameraAngle(kw, v[9]);
}

void RayFileParser::setCameraAngle(const RayToken& kw, double ha) {
  // Princeton files give the half angle, JHU/UVA files the full one.
  const double half = m_dialect == Dialect::Princeton ? ha : 0.5 * ha;
  // Read after the whole tree, no command is current to name itself in the message.
  const std::string who = m_current ? std::string() : "#camera: ";
  if (half >= 0.5 * std::numbers::pi)
    fail(kw, fmt::format("{}the angle ha = {} is too wide: the {} dialect reads it as the {} vertical angle, and "
                         "angles are in radians",
                         who, ha, m_dialect == Dialect::Princeton ? "princeton" : "jhu",
                         m_dialect == Dialect::Princeton ? "half" : "full"));
  m_scene.camera.halfAngle = half;
}

void RayFileParser::onBackground(const RayCommand& cmd) {
  const auto& v = numbers(cmd);
  expectCount(cmd, 3, "r g b");
  if (!m_topLevel) return warn(keywordOf(cmd), "ignored in an included file");
  if (m_backgroundAt)
    return warn(keywordOf(cmd), fmt::format("ignored: the first one, at {}, wins", where(*m_backgroundAt)));
  m_scene.background = vec(v, 0);
  m_backgroundAt = locate(keywordOf(cmd));
}

void RayFileParser::onAmbient(const RayCommand& cmd) {
  const auto& v = numbers(cmd);
  expectCount(cmd, 3, "r g b");
  if (!m_topLevel) return warn(keywordOf(cmd), "ignored in an included file");
  if (m_ambientAt) return warn(keywordOf(cmd), fmt::format("ignored: the first one, at {}, wins", where(*m_ambientAt)));
  m_scene.ambient = vec(v, 0);
  m_ambientAt = locate(keywordOf(cmd));
}

void RayFileParser::onCount(const RayCommand& cmd) {
  const auto& v = numbers(cmd);
  expectCount(cmd, 1, "n");
  const RayToken& kw = keywordOf(cmd);
  const int n = integer(arg(cmd, 0), v[0], "the count");
  if (n < 0) fail(kw, fmt::format("the count must not be negative, got {}", n));
  DeclaredCount* target = kw.text == "#light_num"      ? &m_lightNum
                          : kw.text == "#material_num" ? &m_materialNum
                          : kw.text == "#texture_num"  ? &m_textureNum
                          : kw.text == "#vertex_num"   ? &m_vertexNum
                                                       : &m_rayFileNum;
  if (target->given) warn(kw, "given twice; the last one is compared with what follows");
  *target = DeclaredCount{true, n, locate(kw)};
}

// Attenuation colour / (ca + la·d + qa·d²) must stay finite and positive at every distance.
void RayFileParser::readAttenuation(const RayCommand& cmd, const std::vector<double>& v, std::size_t i,
                                    LightDesc& light) {
  if (v[i] < 0 || v[i + 1] < 0 || v[i + 2] < 0) fail(keywordOf(cmd), "attenuation coefficients must not be negative");
  light.constantAtten = v[i];
  light.linearAtten = v[i + 1];
  light.quadraticAtten = v[i + 2];
  if (v[i] == 0 && v[i + 1] == 0 && v[i + 2] == 0) {
    warn(keywordOf(cmd), "attenuation 0 0 0 would divide by zero; using 1 0 0");
    light.constantAtten = 1;
  }
}

void RayFileParser::onLightDir(const RayCommand& cmd) {
  const auto& v = numbers(cmd);
  LightDesc light;
  light.kind = LightKind::Directional;
  const std::size_t at = readLightColours(v, 6, false, light);
  if (at == 0) {
    failCount(cmd, "6 numbers (r g b dx dy dz) or 12 (ambient, diffuse, specular colours, direction)");
  }
  if (lengthSquared(vec(v, at)) == 0) fail(keywordOf(cmd), "the direction is zero");
  light.direction = normalize(vec(v, at));
  addLight(cmd, light);
}

void RayFileParser::onLightPoint(const RayCommand& cmd) {
  const auto& v = numbers(cmd);
  LightDesc light;
  light.kind = LightKind::Point;
  const std::size_t at = readLightColours(v, 9, true, light);
  if (at == 0) {
    failCount(cmd,
              "9 numbers (r g b px py pz ca la qa) or 15 (ambient, diffuse, specular colours, position, "
              "attenuation), either with an optional radius");
  }
  light.position = vec(v, at);
  readAttenuation(cmd, v, at + 3, light);
  if (v.size() == at + 7) light.radius = v[at + 6];
  if (light.radius < 0) fail(keywordOf(cmd), fmt::format("negative radius {}", light.radius));
  addLight(cmd, light);
}

void RayFileParser::onLightSpot(const RayCommand& cmd) {
  const auto& v = numbers(cmd);
  LightDesc light;
  light.kind = LightKind::Spot;
  const std::size_t at = readLightColours(v, 14, true, light);
  if (at == 0) {
    failCount(cmd,
              "14 numbers (r g b px py pz dx dy dz ca la qa sc sd) or 20 (ambient, diffuse, specular "
              "colours, then the rest), either with an optional radius");
  }
  const RayToken& kw = keywordOf(cmd);
  light.position = vec(v, at);
  if (lengthSquared(vec(v, at + 3)) == 0) fail(kw, "the direction is zero");
  light.direction = normalize(vec(v, at + 3));
  readAttenuation(cmd, v, at + 6, light);
  light.spotCutoff = v[at + 9];
  light.spotDropoff = v[at + 10];
  if (light.spotCutoff < 0) fail(kw, fmt::format("negative cut-off angle {}", light.spotCutoff));
  if (light.spotDropoff < 0) fail(kw, fmt::format("negative drop-off exponent {}", light.spotDropoff));
  if (light.spotCutoff > std::numbers::pi) {
    warn(kw, fmt::format("cut-off angle {} is over π (angles are in radians); the light shines everywhere",
                         light.spotCutoff));
    light.spotCutoff = std::numbers::pi;
  }
  if (v.size() == at + 12) light.radius = v[at + 11];
  if (light.radius < 0) fail(kw, fmt::format("negative radius {}", light.radius));
  addLight(cmd, light);
}

void RayFileParser::addLight(const RayCommand& cmd, LightDesc light) {
  ++m_lightCount;
  // A sub-scene contributes geometry only, as the courses' readers did.
  if (!m_topLevel) return warn(keywordOf(cmd), "ignored in an included file (only its geometry is used)");
  m_scene.lights.push_back(m_groups.back().transform.apply(light));
}

void RayFileParser::onTexture(const RayCommand& cmd) {
  const RayToken& name = singleWord(cmd, "file name");
  const std::string path = resolvePath(name);
  const auto cached = m_state.textureByPath.find(path);
  if (cached != m_state.textureByPath.end()) {
    m_textures.push_back(cached->second);
    return;
  }
  TextureDesc texture;
  texture.path = path;
  try {
    texture.image = loadTexture(path, m_state.textureBytesLeft);
  } catch (const FileAccessError& e) {
    fail(keywordOf(cmd), fmt::format("cannot open texture '{}' (looked for '{}'): {}", quotedToken(name.text),
                                     quotedToken(path), e.reason()));
  } catch (const std::bad_alloc&) {
    fail(keywordOf(cmd), fmt::format("cannot load texture '{}': out of memory", quotedToken(name.text)));
  } catch (const std::exception& e) {
    fail(keywordOf(cmd), fmt::format("cannot load texture '{}': {}", quotedToken(name.text), e.what()));
  }
  const int index = int(m_scene.textures.size());
  m_scene.textures.push_back(std::move(texture));
  m_state.textureByPath.emplace(path, index);
  m_textures.push_back(index);
}

void RayFileParser::onMaterial(const RayCommand& cmd) {
  const RayToken& kw = keywordOf(cmd);
  std::size_t n = 0;
  while (n < cmd.argCount && looksNumeric(arg(cmd, n).text)) ++n;
  if (n != 16 && n != 18)
    fail(kw, fmt::format("expected 16 numbers (Princeton: ambient diffuse specular emissive ks kt ir tex) or 18 "
                         "(JHU/UVA: emissive ambient diffuse specular n transparent ir tex) before the name, got {}",
                         n));
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = number(arg(cmd, i));

  MaterialDesc mat;
  const Dialect layout = n == 16 ? Dialect::Princeton : Dialect::Jhu;
  if (layout != m_dialect)
    warn(kw, fmt::format("{}-number layout in a file read as {}; read by its count", n,
                         m_dialect == Dialect::Princeton ? "princeton" : "jhu"));
  double texValue = 0;
  if (layout == Dialect::Princeton) {
    mat.ambient = vec(v, 0);
    mat.diffuse = vec(v, 3);
    mat.specular = vec(v, 6);
    mat.emissive = vec(v, 9);
    mat.shininess = 128.0 * v[12];  // as the courses' OpenGL previews scaled ks
    mat.transmission = Vec3(v[13]);
    mat.ior = v[14];
    texValue = v[15];
  } else {
    mat.emissive = vec(v, 0);
    mat.ambient = vec(v, 3);
    mat.diffuse = vec(v, 6);
    mat.specular = vec(v, 9);
    mat.shininess = v[12];
    mat.transmission = vec(v, 13);
    mat.ior = v[16];
    texValue = v[17];
  }
  if (mat.shininess < 0) fail(kw, fmt::format("negative Phong exponent {}", mat.shininess));
  if (mat.ior <= 0) {
    // Real files write 0 for opaque materials (dog.ray); only a transparent one needs an index.
    if (mat.hasTransmission()) warn(kw, fmt::format("refractive index {} is not positive; using 1", mat.ior));
    mat.ior = 1;
  }
  const int tex = integer(arg(cmd, n - 1), texValue, "the texture index");
  if (tex < -1 || tex >= int(m_textures.size()))
    fail(kw, fmt::format("texture index {} out of range ({} textures defined; -1 is none)", tex, m_textures.size()));
  mat.texture = tex < 0 ? -1 : m_textures[std::size_t(tex)];

  if (n < cmd.argCount) mat.name = materialName(arg(cmd, n).text);
  if (n + 1 < cmd.argCount) {
    mat.gloss = number(arg(cmd, n + 1));
    if (mat.gloss < 0) fail(kw, fmt::format("negative gloss {}", mat.gloss));
  }
  if (n + 2 < cmd.argCount)
    fail(arg(cmd, n + 2), fmt::format("unexpected '{}' after the name and gloss", arg(cmd, n + 2).text));
  m_materials.push_back(int(m_scene.materials.size()));
  m_scene.materials.push_back(std::move(mat));
}

void RayFileParser::onVertex(const RayCommand& cmd) {
  const auto& v = numbers(cmd);
  expectCount(cmd, 8, "px py pz nx ny nz s t");
  VertexDesc vertex;
  vertex.position = vec(v, 0);
  vertex.normal = normalize(vec(v, 3));  // stays zero when zero: use the face normal
  vertex.uv = Vec2{v[6], v[7]};
  m_vertices.push_back(vertex);
}

void RayFileParser::onRayFile(const RayCommand& cmd) {
  if (cmd.argCount >= 1 && isMeshPath(arg(cmd, 0).text)) return onMeshFile(cmd);
  const RayToken& kw = keywordOf(cmd);
  const RayToken& name = singleWord(cmd, "path");
  const std::string path = resolvePath(name);
  if (m_state.includedFrom.size() >= kMaxIncludeDepth)
    fail(kw, fmt::format("includes nest more than {} deep ({} -> ... -> {} -> {}; the whole chain below)",
                         kMaxIncludeDepth, m_state.openNames.front(), m_path, quotedToken(path)));
  std::string source;
  try {
    source = readRegularFile(path, "included file");
  } catch (const FileAccessError& e) {
    fail(kw,
         fmt::format("cannot open '{}' (looked for '{}'): {}", quotedToken(name.text), quotedToken(path), e.reason()));
  } catch (const std::bad_alloc&) {
    fail(kw, fmt::format("cannot read '{}': out of memory", quotedToken(name.text)));
  }
  std::error_code ec;
  const std::string canonical = fs::weakly_canonical(path, ec).string();
  const auto open = std::find(m_state.openFiles.begin(), m_state.openFiles.end(), canonical);
  if (open != m_state.openFiles.end()) {
    std::string chain;
    for (auto it = m_state.openNames.begin() + (open - m_state.openFiles.begin()); it != m_state.openNames.end(); ++it)
      chain += *it + " -> ";
    fail(kw, fmt::format("include cycle: {}{}", chain, path));
  }
  m_state.openFiles.push_back(canonical);
  m_state.openNames.push_back(path);
  m_state.includedFrom.push_back(locate(kw));
  RayFileParser child(m_state, path, std::move(source), m_dialectGuessed ? Dialect::Auto : m_dialect, false);
  child.parse();
  m_state.includedFrom.pop_back();
  m_state.openNames.pop_back();
  m_state.openFiles.pop_back();
  m_rayFiles.push_back(std::move(child.geometry()));
}

}  // namespace raygrid
