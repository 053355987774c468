#include "raygrid/io/scene_loader.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <stdexcept>
#include <string_view>

#include "raygrid/io/mesh_reader.h"
#include "raygrid/io/nff_reader.h"
#include "raygrid/io/obj_reader.h"
#include "raygrid/io/ray_reader.h"

namespace raygrid {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

bool endsWith(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

SceneDesc loadScene(const std::string& path, const LoadOptions& options) {
  // Checked here so that every format reports a missing file the same way, before any reader
  // (or xz) gets to phrase it.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw std::runtime_error("cannot open scene '" + path + "': no such file");
  if (std::filesystem::is_directory(status))
    throw std::runtime_error("cannot open scene '" + path + "': it is a directory");

  const std::string name = lower(std::filesystem::path(path).filename().string());
  if (endsWith(name, ".nff") || endsWith(name, ".nff.xz"))
    return readNffFile(path, NffReadOptions{options.nffConeSegments});
  if (endsWith(name, ".obj") || endsWith(name, ".obj.xz")) return readObjFile(path);
  if (isMeshFile(name)) return readMeshFile(path);
  if (endsWith(name, ".ray")) {
    RayReadOptions rayOptions;
    rayOptions.dialect = options.dialect;
    rayOptions.lenient = options.lenient;
    return readRayFile(path, rayOptions);
  }
  const std::string ext = std::filesystem::path(name).extension().string();
  throw std::runtime_error("cannot read scene '" + path + "': unknown extension '" + ext +
                           "' (supported: " + std::string(kSceneExtensions) + ")");
}

}  // namespace raygrid
