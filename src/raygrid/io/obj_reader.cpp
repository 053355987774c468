#include "raygrid/io/obj_reader.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "raygrid/io/image_io.h"
#include "raygrid/io/polygon_triangulation.h"
#include "raygrid/io/scene_error.h"

namespace raygrid {
namespace {

namespace fs = std::filesystem;

// tinyobjloader reports problems as free text, some ending in "(line N.)"; pull N out so that
// the message can be located like every other scene error.
int lineNumberIn(const std::string& message) {
  static const std::regex kLine(R"(line (\d+))");
  std::smatch m;
  if (std::regex_search(message, m, kLine)) return std::stoi(m[1].str());
  return 0;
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
void convertMaterials(const std::vector<tinyobj::material_t>& materials, const std::string& objPath,
                      SceneDesc& scene) {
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
        try {
          TextureDesc tex;
          tex.path = key;
          tex.image = loadImage(key);
          found = textureIndex.emplace(key, int(scene.textures.size())).first;
          scene.textures.push_back(std::move(tex));
        } catch (const std::runtime_error& e) {
          scene.warnings.push_back(formatLocated(SourceLocation{objPath, 0, 0}, "warning",
                                                 "material '" + src.name + "': map_Kd not loaded, untextured: " +
                                                     e.what()));
          textureIndex.emplace(key, -1);
          found = textureIndex.find(key);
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
std::pair<int, std::string> faceLine(const std::string& path, std::size_t face, std::size_t faces) {
  std::ifstream in(path);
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

class MeshConverter {
 public:
  MeshConverter(const tinyobj::attrib_t& attrib, const std::string& path, std::size_t faces, SceneDesc& scene)
      : m_attrib(attrib), m_path(path), m_faces(faces), m_scene(scene) {}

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
    v.position = Vec3(a.vertices[3 * i.vertex_index], a.vertices[3 * i.vertex_index + 1],
                      a.vertices[3 * i.vertex_index + 2]);
    if (i.normal_index >= 0)
      v.normal = normalize(Vec3(a.normals[3 * i.normal_index], a.normals[3 * i.normal_index + 1],
                                a.normals[3 * i.normal_index + 2]));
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
    const auto [line, text] = faceLine(m_path, m_faceNumber, m_faces);
    throw SceneError(SourceLocation{m_path, line, 0},
                     "face corner " + std::to_string(corner + 1) + " refers to " + refers + ", but the file has " +
                         std::to_string(count) + " " + whats + "; expected an index from 1 to " + std::to_string(count) +
                         " (or from -1 back to -" + std::to_string(count) + ")",
                     text);
  }

  const tinyobj::attrib_t& m_attrib;
  std::string m_path;
  std::size_t m_faces;  // in all shapes
  std::size_t m_faceNumber = 0;
  SceneDesc& m_scene;
  std::vector<VertexDesc> m_face;
  std::vector<Vec3> m_positions;
  std::size_t m_degenerate = 0;
};

}  // namespace

SceneDesc readObjFile(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw std::runtime_error("cannot open scene '" + path + "': no such file");

  const fs::path objDir = fs::path(path).parent_path();
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // ours handles concave faces; tinyobjloader's fan does not
  config.vertex_color = false;
  config.mtl_search_path = objDir.empty() ? std::string("./") : objDir.string() + "/";

  tinyobj::ObjReader reader;
  const bool ok = reader.ParseFromFile(path, config);
  if (!ok) {
    const std::vector<std::string> lines = nonEmptyLines(reader.Error());
    const std::string message = lines.empty() ? std::string("tinyobjloader could not read the file") : lines.front();
    throw SceneError(SourceLocation{path, lineNumberIn(message), 0}, message);
  }

  SceneDesc scene;
  scene.sourcePath = path;
  scene.hasCamera = false;
  for (const std::string& w : nonEmptyLines(reader.Warning() + reader.Error()))
    scene.warnings.push_back(formatLocated(SourceLocation{path, lineNumberIn(w), 0}, "warning", w));

  convertMaterials(reader.GetMaterials(), path, scene);
  std::size_t faces = 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) faces += shape.mesh.num_face_vertices.size();
  MeshConverter converter(reader.GetAttrib(), path, faces, scene);
  for (const tinyobj::shape_t& shape : reader.GetShapes()) converter.convert(shape);
  if (converter.degenerateFaces() > 0)
    scene.warnings.push_back(formatLocated(SourceLocation{path, 0, 0}, "warning",
                                           std::to_string(converter.degenerateFaces()) +
                                               " degenerate face(s) with no area skipped"));
  return scene;
}

}  // namespace raygrid
