#include "raygrid/io/mesh_reader.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <cctype>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "raygrid/io/image_io.h"
#include "raygrid/io/ply_face_lists.h"
#include "raygrid/io/scene_error.h"

namespace raygrid {
namespace {

namespace fs = std::filesystem;

std::string lowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

[[noreturn]] void fail(const std::string& path, const std::string& message) {
  throw SceneError(SourceLocation{path, 0, 0}, message);
}

Color color(const aiColor3D& c) { return Color(c.r, c.g, c.b); }

// Materials and their base-colour textures. glTF's metallic-roughness model is mapped onto
// raygrid's Phong terms: base colour as diffuse, no mirror (as OBJ's illum 2), emission as is.
class MaterialConverter {
 public:
  MaterialConverter(const aiScene& ai, const std::string& path, SceneDesc& scene, std::uint64_t& textureBudget)
      : m_ai(ai), m_path(path), m_dir(fs::path(path).parent_path()), m_scene(scene), m_textureBudget(textureBudget) {}

  void convertAll() {
    for (unsigned i = 0; i < m_ai.mNumMaterials; ++i) m_scene.materials.push_back(convert(*m_ai.mMaterials[i]));
  }

 private:
  MaterialDesc convert(const aiMaterial& src) {
    MaterialDesc m;
    aiString name;
    if (src.Get(AI_MATKEY_NAME, name) == AI_SUCCESS) m.name = name.C_Str();
    aiColor3D c;
    if (src.Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS) m.diffuse = color(c);
    aiColor4D base;
    if (src.Get(AI_MATKEY_BASE_COLOR, base) == AI_SUCCESS) m.diffuse = Color(base.r, base.g, base.b);
    m.ambient = m.diffuse * 0.25;
    m.specular = Color(0.0);
    if (src.Get(AI_MATKEY_COLOR_SPECULAR, c) == AI_SUCCESS) m.specular = color(c);
    float shininess = 0;
    if (src.Get(AI_MATKEY_SHININESS, shininess) == AI_SUCCESS && shininess > 0) m.shininess = shininess;
    if (src.Get(AI_MATKEY_COLOR_EMISSIVE, c) == AI_SUCCESS) m.emissive = color(c);
    m.specularReflects = false;
    float opacity = 1;
    if (src.Get(AI_MATKEY_OPACITY, opacity) == AI_SUCCESS)
      m.transmission = Color(1.0 - std::clamp(double(opacity), 0.0, 1.0));
    aiString texture;
    if (src.GetTexture(aiTextureType_BASE_COLOR, 0, &texture) == AI_SUCCESS ||
        src.GetTexture(aiTextureType_DIFFUSE, 0, &texture) == AI_SUCCESS)
      m.texture = textureIndex(texture.C_Str(), m.name);
    return m;
  }

  int textureIndex(const std::string& name, const std::string& material) {
    const auto found = m_textures.find(name);
    if (found != m_textures.end()) return found->second;
    int index = -1;
    try {
      TextureDesc tex;
      if (const aiTexture* embedded = m_ai.GetEmbeddedTexture(name.c_str())) {
        tex.path = m_path + ":" + name;
        if (embedded->mHeight != 0)
          fail(m_path, "texture '" + name + "': uncompressed embedded textures are not supported");
        const auto* bytes = reinterpret_cast<const unsigned char*>(embedded->pcData);
        tex.image =
            decodeTexture(std::vector<unsigned char>(bytes, bytes + embedded->mWidth), tex.path, m_textureBudget);
      } else {
        tex.path = (m_dir / name).lexically_normal().string();
        tex.image = loadTexture(tex.path, m_textureBudget);
      }
      index = int(m_scene.textures.size());
      m_scene.textures.push_back(std::move(tex));
    } catch (const std::runtime_error& e) {
      m_scene.warnings.push_back(
          formatLocated(SourceLocation{m_path, 0, 0}, "warning",
                        "material '" + material + "': texture not loaded, untextured: " + e.what()));
    }
    m_textures.emplace(name, index);
    return index;
  }

  const aiScene& m_ai;
  std::string m_path;
  fs::path m_dir;
  SceneDesc& m_scene;
  std::map<std::string, int> m_textures;
  std::uint64_t& m_textureBudget;  // what the textures may still take
};

VertexDesc vertexOf(const aiMesh& mesh, unsigned i) {
  VertexDesc v;
  const aiVector3D& p = mesh.mVertices[i];
  v.position = Vec3(p.x, p.y, p.z);
  if (mesh.mNormals) {
    const aiVector3D& n = mesh.mNormals[i];
    v.normal = normalize(Vec3(n.x, n.y, n.z));
    if (!isFinite(v.normal)) v.normal = Vec3(0, 0, 0);  // use the face normal
  }
  if (mesh.mTextureCoords[0]) v.uv = Vec2{mesh.mTextureCoords[0][i].x, mesh.mTextureCoords[0][i].y};
  return v;
}

void addTriangle(const aiMesh& mesh, unsigned a, unsigned b, unsigned c, int material, SceneDesc& scene) {
  TriangleDesc t;
  t.v[0] = vertexOf(mesh, a), t.v[1] = vertexOf(mesh, b), t.v[2] = vertexOf(mesh, c);
  t.material = material;
  t.hasUv = mesh.mTextureCoords[0] != nullptr;
  scene.triangles.push_back(t);
}

}  // namespace

bool isMeshFile(const std::string& path) {
  const std::string ext = lowerExtension(path);
  return ext == ".ply" || ext == ".gltf" || ext == ".glb" || ext == ".stl";
}

SceneDesc readMeshFile(const std::string& path, std::uint64_t* textureBudgetLeft) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw std::runtime_error("cannot open scene '" + path + "': no such file");
  const bool ply = lowerExtension(path) == ".ply";
  // PLY index lists are read by raygrid itself, before assimp sees the file: assimp 5.2 reads a
  // triangle strip as one wrong triangle and aborts on a truncated face list, and its messages
  // name no line. assimp then reads the vertices, which it keeps in file order.
  std::vector<std::array<std::uint32_t, 3>> plyTriangles;
  std::size_t plyVertices = 0;
  if (ply) {
    plyVertices = readPlyLayout(path).vertexCount;
    plyTriangles = readPlyTriangles(path);
  }

  Assimp::Importer importer;
  // Points and lines come out as meshes of their own (SortByPType) and are skipped.
  const unsigned flags = ply ? unsigned(aiProcess_ValidateDataStructure)
                             : unsigned(aiProcess_Triangulate | aiProcess_PreTransformVertices |
                                        aiProcess_ValidateDataStructure | aiProcess_SortByPType);
  const aiScene* ai = importer.ReadFile(path, flags);
  if (!ai || (ai->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || !ai->mRootNode)
    fail(path, std::string("cannot read the mesh: ") + importer.GetErrorString());

  SceneDesc scene;
  scene.sourcePath = path;
  std::uint64_t ownBudget = kTextureBudgetBytes;
  MaterialConverter(*ai, path, scene, textureBudgetLeft ? *textureBudgetLeft : ownBudget).convertAll();
  auto materialOf = [&](const aiMesh& mesh) {
    return mesh.mMaterialIndex < scene.materials.size() ? int(mesh.mMaterialIndex) : -1;
  };
  // A PLY file names no material; assimp gives it a grey default, which the default material is.
  if (ply) scene.materials.clear();

  if (ply) {
    if (ai->mNumMeshes != 1 || ai->mMeshes[0]->mNumVertices != plyVertices)
      fail(path, "assimp did not read the file's " + std::to_string(plyVertices) + " vertices as one list");
    const aiMesh& mesh = *ai->mMeshes[0];
    for (const auto& t : plyTriangles) addTriangle(mesh, t[0], t[1], t[2], -1, scene);
    if (scene.triangles.empty()) fail(path, "the file holds no triangles");
    return scene;
  }
  for (unsigned m = 0; m < ai->mNumMeshes; ++m) {
    const aiMesh& mesh = *ai->mMeshes[m];
    const int material = materialOf(mesh);
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (unsigned k = 0; k < 3; ++k)
        if (face.mIndices[k] >= mesh.mNumVertices)
          fail(path, "face " + std::to_string(f) + " refers to vertex " + std::to_string(face.mIndices[k]) + " of " +
                         std::to_string(mesh.mNumVertices));
      addTriangle(mesh, face.mIndices[0], face.mIndices[1], face.mIndices[2], material, scene);
    }
  }
  if (scene.triangles.empty()) fail(path, "the file holds no triangles");
  return scene;
}

}  // namespace raygrid
