#include "raygrid/cli/scene_setup.h"

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <unistd.h>

#include <fmt/format.h>

#include "raygrid/io/camera_path.h"
#include "raygrid/io/image_io.h"
#include "raygrid/io/scene_loader.h"
#include "raygrid/render/aov.h"
#include "raygrid/scene/default_light.h"

namespace raygrid {

Resolution parseResolution(const std::string& text) {
  auto num = [&](std::string_view s) {
    int v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size() || v <= 0 || v > 65536)
      throw std::invalid_argument(fmt::format("resolution '{}': expected WxH or N with 1 <= N <= 65536", text));
    return v;
  };
  const auto x = text.find('x');
  if (x == std::string::npos) {
    const int n = num(text);
    return {n, n};
  }
  return {num(std::string_view(text).substr(0, x)), num(std::string_view(text).substr(x + 1))};
}

Dialect parseDialect(const std::string& text) {
  if (text == "auto") return Dialect::Auto;
  if (text == "princeton") return Dialect::Princeton;
  if (text == "jhu" || text == "uva") return Dialect::Jhu;
  throw std::invalid_argument(fmt::format("dialect '{}': expected auto, princeton, jhu or uva", text));
}

void checkFilmFits(int width, int height) {
  // The film holds a colour sum and a weight sum per pixel.
  const double bytes = double(width) * double(height) * double(sizeof(Color) + sizeof(double));
  const double physical = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (physical > 0 && bytes > 0.5 * physical)
    throw std::runtime_error(
        fmt::format("image {}x{} needs {:.1f} GiB of film, more than half of this machine's {:.1f} GiB", width, height,
                    bytes / (1 << 30), physical / (1 << 30)));
}

namespace {

// access() would say yes to root on a read-only mount or in /proc: only creating a file tells.
void probeFolder(const std::filesystem::path& folder, const std::string& what, const std::string& path) {
  std::string probe = (folder / ".raygrid-probe-XXXXXX").string();
  const int fd = mkstemp(probe.data());
  if (fd < 0)
    throw std::runtime_error(
        fmt::format("{} {}: cannot create a file in '{}': {}", what, path, folder.string(), std::strerror(errno)));
  ::close(fd);
  ::unlink(probe.c_str());
}

}  // namespace

void checkCanCreate(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw std::runtime_error(fmt::format("{} {}: is a folder", what, path));
  const fs::path folder = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  if (!fs::is_directory(folder, ec))
    throw std::runtime_error(fmt::format("{} {}: the folder '{}' does not exist", what, path, folder.string()));
  probeFolder(folder, what, path);
}

void checkCanCreateFolder(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path existing = fs::absolute(path, ec);
  while (!fs::exists(existing, ec) && existing.has_parent_path() && existing != existing.parent_path())
    existing = existing.parent_path();
  if (!fs::is_directory(existing, ec))
    throw std::runtime_error(fmt::format("{} {}: '{}' is not a folder", what, path, existing.string()));
  probeFolder(existing, what, path);
}

void checkSceneOptions(const SceneOptions& opt) {
  (void)opt.loadOptions();
  (void)opt.gridSettings();
}

LoadedWorld loadWorld(const SceneOptions& opt, std::FILE* messages, const std::function<void(SceneDesc&)>& adjust) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  SceneDesc desc = loadScene(opt.path, opt.loadOptions());
  const auto t1 = Clock::now();
  if (messages) {
    for (const auto& w : desc.warnings) fmt::print(messages, "{}\n", w);
    if (!desc.dialectNote.empty()) fmt::print(messages, "{}\n", desc.dialectNote);
  }
  if (opt.shading) {
    const bool lit = opt.defaultLight && addDefaultLight(desc);
    if (messages && lit) fmt::print(messages, "{}\n", defaultLightNote(desc.sourcePath));
    if (messages && desc.lights.empty())
      fmt::print(messages,
                 "{}: warning: the scene has no lights: the image shows only emission, ambient and background\n",
                 desc.sourcePath);
  }
  if (adjust) adjust(desc);
  const auto t2 = Clock::now();
  World world = World::build(desc, opt.gridSettings());
  const auto t3 = Clock::now();
  return LoadedWorld{std::move(desc), std::move(world), std::chrono::duration<double>(t1 - t0).count(),
                     std::chrono::duration<double>(t3 - t2).count()};
}

void checkBeforeLoading(const RenderOptions& opt) {
  // A camera path renders one numbered image per camera; the first one's name stands for all.
  const std::string output = opt.cameraPath.empty() ? opt.output : framePath(opt.output, 0);
  checkCanCreate(output, "output image");
  checkOutputPath(output);
  checkSceneOptions(opt.scene);
  if (!opt.resolution.empty()) {
    const Resolution r = parseResolution(opt.resolution);
    checkFilmFits(r.width, r.height);
  }
}

RenderSettings renderSettingsFor(const RenderOptions& opt, const SceneDesc& desc) {
  RenderSettings settings = opt.settings;
  const Resolution res =
      opt.resolution.empty() ? Resolution{desc.imageWidth, desc.imageHeight} : parseResolution(opt.resolution);
  if (res.width > 0 && res.height > 0) {
    settings.width = res.width;
    settings.height = res.height;
  }
  settings.aov = parseAov(opt.aov).value_or(Aov::Color);
  checkFilmFits(settings.width, settings.height);
  return settings;
}

}  // namespace raygrid
