#include "raygrid/io/ray_reader.h"

#include <filesystem>
#include <system_error>
#include <utility>

#include "raygrid/io/ray_file_parser.h"

namespace raygrid {

SceneDesc readRayFile(const std::string& path, const RayReadOptions& options) {
  SceneDesc scene;
  scene.sourcePath = path;
  RayReadState state;
  state.forced = options.dialect;
  state.lenient = options.lenient;
  state.scene = &scene;
  std::error_code ec;
  state.openFiles.push_back(std::filesystem::weakly_canonical(path, ec).string());
  state.openNames.push_back(path);

  RayFileParser top(state, path, Dialect::Auto, true);
  top.parse();
  RayGeometry& geometry = top.geometry();
  scene.triangles = std::move(geometry.triangles);
  scene.spheres = std::move(geometry.spheres);
  scene.planes = std::move(geometry.planes);
  scene.dialect = top.dialect();
  scene.dialectNote = top.dialectNote();
  return scene;
}

}  // namespace raygrid
