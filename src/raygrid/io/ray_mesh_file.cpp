// #ray_file with a mesh: `#ray_file mesh.ply [m]` reads an OBJ (or .obj.xz), PLY, glTF or STL mesh as a
// sub-scene that #ray_file_instance places. Part of RayFileParser (ray_file_parser.h).
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <stdexcept>

#include "raygrid/io/mesh_reader.h"
#include "raygrid/io/obj_reader.h"
#include "raygrid/io/ray_file_parser.h"

namespace raygrid {

bool RayFileParser::isMeshPath(std::string_view name) {
  if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return lower.ends_with(".obj") || lower.ends_with(".obj.xz") || isMeshFile(lower);
}

void RayFileParser::onMeshFile(const RayCommand& cmd) {
  const RayToken& kw = keywordOf(cmd);
  if (cmd.argCount > 2)
    fail(arg(cmd, 2),
         fmt::format("unexpected '{}': expected a mesh path and an optional material index", arg(cmd, 2).text));
  const RayToken& name = arg(cmd, 0);
  const std::string path = resolvePath(name);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    fail(kw, fmt::format("cannot open '{}' (looked for '{}')", name.text, path));
  // The material that overrides the mesh's own, in the scene's numbering; -2: keep the mesh's.
  int override = -2;
  if (cmd.argCount == 2) {
    const int m = integer(arg(cmd, 1), number(arg(cmd, 1)), "the material index");
    if (m < -1 || m >= int(m_materials.size()))
      fail(arg(cmd, 1), fmt::format("material index {} out of range ({} materials defined; -1 is the default)", m,
                                    m_materials.size()));
    override = m < 0 ? -1 : m_materials[std::size_t(m)];
  }

  SceneDesc mesh;
  try {
    // The scene's texture budget is the meshes' too: including many meshes does not multiply it.
    mesh =
        isMeshFile(path) ? readMeshFile(path, &m_state.textureBytesLeft) : readObjFile(path, &m_state.textureBytesLeft);
  } catch (const std::runtime_error& e) {
    // The mesh's own message names the mesh file; this says which scene asked for it.
    throw std::runtime_error(fmt::format("{}\n{}", e.what(), formatLocated(locate(kw), "note", "included from here")));
  }
  for (std::string& w : mesh.warnings) m_scene.warnings.push_back(std::move(w));
  const int textureBase = int(m_scene.textures.size());
  const int materialBase = int(m_scene.materials.size());
  if (override == -2) {
    for (TextureDesc& t : mesh.textures) m_scene.textures.push_back(std::move(t));
    for (MaterialDesc& m : mesh.materials) {
      if (m.texture >= 0) m.texture += textureBase;
      m_scene.materials.push_back(std::move(m));
    }
  }
  RayGeometry geometry;
  geometry.triangles.reserve(mesh.triangles.size());
  for (TriangleDesc t : mesh.triangles) {
    if (override != -2)
      t.material = override;
    else if (t.material >= 0)
      t.material += materialBase;
    geometry.triangles.push_back(t);
  }
  m_rayFiles.push_back(std::move(geometry));
}

}  // namespace raygrid
