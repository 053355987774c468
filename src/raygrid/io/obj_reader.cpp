#include "raygrid/io/obj_reader.h"

#include <fmt/format.h>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <vector>

#include "raygrid/io/byte_source.h"
#include "raygrid/io/file_access.h"
#include "raygrid/io/image_io.h"
#include "raygrid/io/polygon_triangulation.h"
#include "raygrid/io/scene_error.h"

namespace raygrid {
namespace {

namespace fs = std::filesystem;

// tinyobjloader reports problems as free text, some ending in "(line N.)"; pull N out so that
// the message can be located like every other scene error.
std::int64_t lineNumberIn(const std::string& message) {
  static const std::regex kLine(R"(line (\d+))");
  std::smatch m;
  std::int64_t line = 0;
  if (std::regex_search(message, m, kLine)) std::from_chars(&*m[1].first, &*m[1].first + m[1].length(), line);
  return line;
}

std::vector<std::string> nonEmptyLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  return lines;
}

Color color3(const tinyobj::real_t* c) { return Color(c[0], c[1], c[2]); }

// Texture names are relative to the .mtl that holds them. tinyobjloader does not say which
// .mtl that was, and nearly always it sits beside the .obj; only when the name does not resolve
// there are the folders of the file's mtllib lines tried (a scan of the .obj, so only then).
// Names written with Windows separators are tried with '/' as well.
class TextureFinder {
 public:
  explicit TextureFinder(const std::string& objPath) : m_objPath(objPath), m_objDir(fs::path(objPath).parent_path()) {}

  fs::path resolve(const std::string& name) {
    std::string slashed = name;
    std::replace(slashed.begin(), slashed.end(), '\\', '/');
    if (fs::path(slashed).is_absolute()) return fs::path(slashed);
    std::error_code ec;
    for (const std::string& n : {name, slashed})
      if (fs::exists(m_objDir / n, ec)) return m_objDir / n;
    for (const fs::path& dir : mtlDirs())
      for (const std::string& n : {name, slashed})
        if (fs::exists(dir / n, ec)) return dir / n;
    return m_objDir / slashed;  // absent: the warning names where it was expected first
  }

 private:
  const std::vector<fs::path>& mtlDirs() {
    if (m_scanned) return m_mtlDirs;
    m_scanned = true;
    std::ifstream in(m_objPath);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("mtllib", 0) != 0) continue;
      std::istringstream words(line.substr(6));
      for (std::string file; words >> file;) {
        std::replace(file.begin(), file.end(), '\\', '/');
        const fs::path dir = (m_objDir / file).parent_path();
        if (std::find(m_mtlDirs.begin(), m_mtlDirs.end(), dir) == m_mtlDirs.end()) m_mtlDirs.push_back(dir);
      }
    }
    return m_mtlDirs;
  }

  std::string m_objPath;
  fs::path m_objDir;
  bool m_scanned = false;
  std::vector<fs::path> m_mtlDirs;
};

// Converts the .mtl materials; textures are shared between materials that name the same file.
void convertMaterials(const std::vector<tinyobj::material_t>& materials, const std::string& objPath, SceneDesc& scene,
                      std::uint64_t& budgetLeft) {
  TextureFinder finder(objPath);
  std::map<std::string, int> textureIndex;
  for (const tinyobj::material_t& src : materials) {
    MaterialDesc m;
    m.name = src.name;
    m.ambient = color3(src.ambient);
    m.diffuse = color3(src.diffuse);
    m.specular = color3(src.specular);
    m.emissive = color3(src.emission);
    m.shininess = src.shininess;
    // Ks is a highlight colour; only the illumination models with ray-traced reflection
    // (illum 3 and up) make it a mirror too.
    m.specularReflects = src.illum >= 3;
    // d (or 1 − Tr, which tinyobjloader folds into dissolve) is opacity; what does not stay
    // passes through, bent by Ni.
    const double opacity = std::clamp(double(src.dissolve), 0.0, 1.0);
    m.transmission = Color(1.0 - opacity);
    m.ior = src.ior > 0 ? src.ior : 1.0;
    if (!src.diffuse_texname.empty()) {
      const fs::path texPath = finder.resolve(src.diffuse_texname);
      const std::string key = texPath.lexically_normal().string();
      auto found = textureIndex.find(key);
      if (found == textureIndex.end()) {
        std::error_code ec;
        if (!fs::exists(texPath, ec)) {
          // Meshes from elsewhere often come without their textures: a warning, not an error.
          scene.warnings.push_back(formatLocated(
              SourceLocation{objPath, 0, 0}, "warning",
              "material '" + quotedToken(src.name) + "': map_Kd '" + quotedToken(key) + "' not found, untextured"));
          found = textureIndex.emplace(key, -1).first;
        } else {
          TextureDesc tex;
          tex.path = key;
          try {
            tex.image = loadTexture(key, budgetLeft);
          } catch (const std::bad_alloc&) {
            throw SceneError(SourceLocation{objPath, 0, 0},
                             "material '" + quotedToken(src.name) + "': map_Kd: out of memory loading '" + key + "'");
          } catch (const std::runtime_error& e) {
            throw SceneError(SourceLocation{objPath, 0, 0},
                             "material '" + quotedToken(src.name) + "': map_Kd: " + e.what());
          }
          found = textureIndex.emplace(key, int(scene.textures.size())).first;
          scene.textures.push_back(std::move(tex));
        }
      }
      m.texture = found->second;
    }
    scene.materials.push_back(std::move(m));
  }
}

// The line of the k-th face (0-based) as tinyobjloader counts them: its 'f' lines of three or
// more corners, in file order, which is the order of its shapes' faces. 0 when the count does
// not come out as tinyobjloader's (the error is then located by the file alone). With its text.
// Scans the text that was parsed, not the file: an .obj.xz holds it compressed.
std::pair<int, std::string> faceLine(std::string_view body, std::size_t face, std::size_t faces) {
  std::istringstream in{std::string(body)};
  std::size_t seen = 0;
  int line = 0;
  std::pair<int, std::string> found{0, ""};
  for (std::string text; std::getline(in, text);) {
    ++line;
    std::istringstream words(text);
    std::string word;
    if (!(words >> word) || word != "f") continue;
    int corners = 0;
    while (words >> word) ++corners;
    if (corners < 3) continue;
    if (seen++ == face) found = {line, text};
  }
  return seen == faces ? found : std::pair<int, std::string>{0, ""};
}

// Reads the .mtl files an OBJ names as every other file is read (file_access.h): a fifo, a device
// or a file outside the readable folders is an error, a missing one a warning (as tinyobjloader
// gives it).
class MaterialLibraryReader : public tinyobj::MaterialReader {
 public:
  MaterialLibraryReader(fs::path dir, const std::string* inMemory) : m_dir(std::move(dir)), m_inMemory(inMemory) {}

  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* materialMap, std::string* warn, std::string* err) override {
    if (m_inMemory) {
      std::istringstream in(*m_inMemory);
      tinyobj::LoadMtl(materialMap, materials, &in, warn, err);
      return true;
    }
    const fs::path path = m_dir / name;
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      if (warn)
        *warn += "material library '" + quotedToken(name) + "' not found (looked for '" + path.string() + "')\n";
      return false;
    }
    std::string text;
    try {
      text = readRegularFile(path.string(), "material library", kMaxMaterialLibraryBytes);
    } catch (const std::exception& e) {
      if (m_error.empty()) m_error = e.what();
      return false;
    }
    std::istringstream in(std::move(text));
    tinyobj::LoadMtl(materialMap, materials, &in, warn, err);
    return true;
  }

  // The first library that could not be read, or empty.
  const std::string& error() const { return m_error; }

 private:
  // A .mtl is text of a few lines a material; no scene's comes near this.
  static constexpr std::uint64_t kMaxMaterialLibraryBytes = std::uint64_t(1) << 28;
  fs::path m_dir;
  const std::string* m_inMemory;
  std::string m_error;
};

// tinyobjloader reads "nan", "inf", "1e999" and words where numbers belong without a word (as 0,
// or as an infinity): the coordinates of v, vn and vt lines are checked here as the .ray and NFF
// readers check theirs, every one a finite number, else an error at its line.
void checkCoordinates(std::string_view text, const std::string& path) {
  std::int64_t line = 0;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    ++line;
    const std::string_view source = text.substr(pos, end - pos);
    pos = end + 1;
    std::string_view l = source;
    auto word = [&l]() {
      const std::size_t start = l.find_first_not_of(" \t\r");
      if (start == std::string_view::npos) return std::string_view();
      l.remove_prefix(start);
      const std::size_t stop = std::min(l.find_first_of(" \t\r"), l.size());
      const std::string_view w = l.substr(0, stop);
      l.remove_prefix(stop);
      return w;
    };
    const std::string_view keyword = word();
    if (keyword != "v" && keyword != "vn" && keyword != "vt") continue;
    const char* what = keyword == "v" ? "vertex" : keyword == "vn" ? "normal" : "texture";
    for (std::string_view w = word(); !w.empty(); w = word()) {
      std::string_view digits = w;
      if (digits.size() > 1 && digits[0] == '+') digits.remove_prefix(1);
      double value = 0;
      const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
      if (ec == std::errc() && ptr == digits.data() + digits.size() && std::isfinite(value)) continue;
      throw SceneError(SourceLocation{path, line, std::int64_t(w.data() - source.data()) + 1},
                       fmt::format("{} coordinate '{}' is not a finite number; expected one", what, quotedToken(w)),
                       std::string(source.substr(0, kMaxQuotedLine + 1)));
    }
  }
}

class MeshConverter {
 public:
  MeshConverter(const tinyobj::attrib_t& attrib, const std::string& path, std::string_view body, std::size_t faces,
                SceneDesc& scene)
      : m_attrib(attrib), m_path(path), m_body(body), m_faces(faces), m_scene(scene) {}

  void convert(const tinyobj::shape_t& shape) {
    const tinyobj::mesh_t& mesh = shape.mesh;
    std::size_t offset = 0;
    for (std::size_t f = 0; f < mesh.num_face_vertices.size(); ++f, ++m_faceNumber) {
      const int n = mesh.num_face_vertices[f];
      const int material = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
      checkIndices(&mesh.indices[offset], n);
      addFace(&mesh.indices[offset], n, material < int(m_scene.materials.size()) ? material : -1);
      offset += std::size_t(n);
    }
  }

  std::size_t degenerateFaces() const { return m_degenerate; }

 private:
  VertexDesc vertex(const tinyobj::index_t& i, bool& hasUv) const {
    VertexDesc v;
    const auto& a = m_attrib;
    v.position =
        Vec3(a.vertices[3 * i.vertex_index], a.vertices[3 * i.vertex_index + 1], a.vertices[3 * i.vertex_index + 2]);
    if (i.normal_index >= 0)
      v.normal = normalize(
          Vec3(a.normals[3 * i.normal_index], a.normals[3 * i.normal_index + 1], a.normals[3 * i.normal_index + 2]));
    if (i.texcoord_index >= 0)
      v.uv = Vec2{a.texcoords[2 * i.texcoord_index], a.texcoords[2 * i.texcoord_index + 1]};
    else
      hasUv = false;
    return v;
  }

  void addFace(const tinyobj::index_t* corners, int n, int material) {
    if (n < 3) return;
    m_face.clear();
    m_positions.clear();
    bool hasUv = true;
    for (int k = 0; k < n; ++k) {
      m_face.push_back(vertex(corners[k], hasUv));
      m_positions.push_back(m_face.back().position);
    }
    auto add = [&](int a, int b, int c) {
      TriangleDesc t;
      t.v[0] = m_face[a], t.v[1] = m_face[b], t.v[2] = m_face[c];
      t.material = material;
      t.hasUv = hasUv;
      m_scene.triangles.push_back(t);
    };
    if (n == 3) {
      add(0, 1, 2);
      return;
    }
    const auto triangles = triangulatePolygon(m_positions);
    if (triangles.empty()) ++m_degenerate;
    for (const auto& t : triangles) add(t[0], t[1], t[2]);
  }

  // tinyobjloader resolves relative indices but checks no range: an index past the file's
  // vertices, normals or texture coordinates is an error here, before anything reads it.
  void checkIndices(const tinyobj::index_t* corners, int n) const {
    const auto& a = m_attrib;
    for (int k = 0; k < n; ++k) {
      const tinyobj::index_t& i = corners[k];
      check(k, "vertex", "vertices", i.vertex_index, a.vertices.size() / 3, false);
      check(k, "normal", "normals", i.normal_index, a.normals.size() / 3, true);
      check(k, "texture coordinate", "texture coordinates", i.texcoord_index, a.texcoords.size() / 2, true);
    }
  }

  void check(int corner, const char* what, const char* whats, int index, std::size_t count, bool optional) const {
    if (optional && index == -1) return;
    if (index >= 0 && std::size_t(index) < count) return;
    const std::string refers = index >= 0 ? std::string(what) + " " + std::to_string(index + 1)
                                          : std::string("a ") + what + " before the first";
    const auto [line, text] = faceLine(m_body, m_faceNumber, m_faces);
    throw SceneError(SourceLocation{m_path, line, 0},
                     "face corner " + std::to_string(corner + 1) + " refers to " + refers + ", but the file has " +
                         std::to_string(count) + " " + whats + "; expected an index from 1 to " +
                         std::to_string(count) + " (or from -1 back to -" + std::to_string(count) + ")",
                     text);
  }

  const tinyobj::attrib_t& m_attrib;
  std::string m_path;
  std::string_view m_body;  // the text parsed, for locating a face
  std::size_t m_faces;      // in all shapes
  std::size_t m_faceNumber = 0;
  SceneDesc& m_scene;
  std::vector<VertexDesc> m_face;
  std::vector<Vec3> m_positions;
  std::size_t m_degenerate = 0;
};

}  // namespace

SceneDesc readObjFile(const std::string& path, std::uint64_t* textureBudgetLeft) {
  std::string text;
  try {
    text = readSceneBytes(path, "scene");
  } catch (const std::bad_alloc&) {
    throw SceneError(SourceLocation{path, 0, 0}, "out of memory reading the file");
  }
  return readObjText(text, path, nullptr, textureBudgetLeft);
}

SceneDesc readObjText(std::string_view text, const std::string& path, const std::string* materialLibrary,
                      std::uint64_t* textureBudgetLeft) {
  if (text.substr(0, 4096).find('\0') != std::string_view::npos)
    throw SceneError(SourceLocation{path, 0, 0}, "binary data, not an OBJ mesh (an OBJ file is text)");
  // A UTF-8 byte-order mark would glue itself to the first line's keyword, which tinyobjloader
  // then skips without a word.
  std::string_view body(text);
  if (body.substr(0, 3) == "\xEF\xBB\xBF") body.remove_prefix(3);

  checkCoordinates(body, path);
  // Relative material libraries are found beside the .obj.
  MaterialLibraryReader materialReader(fs::path(path).parent_path(), materialLibrary);
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> objMaterials;
  std::string warn, err;
  bool ok = false;
  try {
    std::istringstream in{std::string(body)};
    // No triangulation (ours handles concave faces; tinyobjloader's fan does not), no colours.
    ok = tinyobj::LoadObj(&attrib, &shapes, &objMaterials, &warn, &err, &in, &materialReader, false, false);
  } catch (const std::bad_alloc&) {
    throw SceneError(SourceLocation{path, 0, 0}, "out of memory reading the mesh");
  }
  if (!materialReader.error().empty()) throw SceneError(SourceLocation{path, 0, 0}, materialReader.error());
  if (!ok) {
    const std::vector<std::string> lines = nonEmptyLines(err);
    const std::string message = lines.empty() ? std::string("tinyobjloader could not read the file") : lines.front();
    throw SceneError(SourceLocation{path, lineNumberIn(message), 0}, quotedLine(message));
  }

  SceneDesc scene;
  scene.sourcePath = path;
  scene.hasCamera = false;
  for (const std::string& w : nonEmptyLines(warn + err))
    scene.warnings.push_back(formatLocated(SourceLocation{path, lineNumberIn(w), 0}, "warning", quotedLine(w)));

  std::uint64_t ownBudget = kTextureBudgetBytes;
  convertMaterials(objMaterials, path, scene, textureBudgetLeft ? *textureBudgetLeft : ownBudget);
  std::size_t faces = 0;
  for (const tinyobj::shape_t& shape : shapes) faces += shape.mesh.num_face_vertices.size();
  MeshConverter converter(attrib, path, body, faces, scene);
  for (const tinyobj::shape_t& shape : shapes) converter.convert(shape);
  if (converter.degenerateFaces() > 0)
    scene.warnings.push_back(
        formatLocated(SourceLocation{path, 0, 0}, "warning",
                      std::to_string(converter.degenerateFaces()) + " degenerate face(s) with no area skipped"));
  return scene;
}

}  // namespace raygrid
