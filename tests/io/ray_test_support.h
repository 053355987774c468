// What the .ray reader tests share: a scratch folder for scenes written at run time and
// a way to catch the reader's error message.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>

#include "raygrid/io/ray_reader.h"
#include "raygrid/io/scene_error.h"

namespace raygrid::testing {

namespace fs = std::filesystem;

inline fs::path rayDataDir() { return fs::path(RAYGRID_SOURCE_DIR) / "tests" / "data" / "ray"; }
inline fs::path publicScenesDir() { return fs::path(RAYGRID_SHARED_SCENES) / "public"; }

// A fresh folder per test, removed afterwards, so that tests never share files.
class ScratchDir {
 public:
  ScratchDir() {
    static std::atomic<int> counter{0};
    m_path = fs::temp_directory_path() /
             ("raygrid_ray_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(m_path);
    fs::create_directories(m_path);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(m_path, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const fs::path& path() const { return m_path; }

  // Writes text (or bytes) to name inside the folder and returns the full path.
  std::string write(const std::string& name, const std::string& contents) const {
    const fs::path p = m_path / name;
    fs::create_directories(p.parent_path());
    std::ofstream out(p, std::ios::binary);
    out << contents;
    return p.string();
  }

 private:
  fs::path m_path;
};

// The message of the SceneError that reading path throws; records a failure if none is thrown.
inline std::string readError(const std::string& path, const RayReadOptions& options = {}) {
  try {
    readRayFile(path, options);
  } catch (const SceneError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected a SceneError, got another exception: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "expected " << path << " to be rejected";
  return {};
}

// Whether any warning contains text.
inline bool hasWarning(const SceneDesc& scene, const std::string& text) {
  for (const auto& w : scene.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

// A 2x2 ASCII PPM texture: red, green / blue, white.
inline std::string tinyPpm() {
  const unsigned char texels[] = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
  return std::string("P6\n2 2\n255\n") + std::string(reinterpret_cast<const char*>(texels), sizeof texels);
}

}  // namespace raygrid::testing
