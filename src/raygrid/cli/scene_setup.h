// Shared by the subcommands: check what can be checked before reading the scene, then load it,
// report what loading found, add the default light and build the world, all in one place.
// Errors are reported by the caller; these functions throw SceneError or std::runtime_error.
#pragma once

#include <cstdio>
#include <functional>
#include <string>

#include "raygrid/accel/world.h"
#include "raygrid/cli/render_options.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

struct Resolution {
  int width = 0, height = 0;  // 0: not given
};

// "WxH" or "N" (square). Throws std::invalid_argument with a clear message.
Resolution parseResolution(const std::string& text);
Dialect parseDialect(const std::string& text);

// Refuses (std::runtime_error) a film of width x height that could not fit in memory, with a
// clear message instead of a failure inside an allocation.
void checkFilmFits(int width, int height);

// Refuses (std::runtime_error, naming what the file is for) a path at which no file could be
// created: a folder, a folder that does not exist, or one that is not writable. The folder is
// probed with a file of a unique name that is removed at once; the path itself is not touched.
void checkCanCreate(const std::string& path, const std::string& what);
// The same for a folder that is created with its missing parents: the nearest existing one must
// be a folder that takes a new file.
void checkCanCreateFolder(const std::string& path, const std::string& what);

// Every scene option checked without reading the scene (dialect, grid resolution).
void checkSceneOptions(const SceneOptions& opt);

struct LoadedWorld {
  SceneDesc desc;
  World world;
  double loadSeconds = 0, buildSeconds = 0;
};

// Loads opt.path, writes its warnings and dialect to messages (none when null), gives a scene
// without lights the default light when opt.shading and opt.defaultLight (saying so), runs
// adjust on the scene if given (the bench rounds it to float), and builds the world.
LoadedWorld loadWorld(const SceneOptions& opt, std::FILE* messages, const std::function<void(SceneDesc&)>& adjust = {});

}  // namespace raygrid
