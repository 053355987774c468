// What the viewer's window tests share: a two-colour scene whose views are disjoint,
// running commands under Xvfb, and reading the frames and index that --dump-frames writes.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "raygrid/io/image_io.h"
#include "raygrid/scene/image.h"

namespace raygrid::viewertest {

namespace fs = std::filesystem;

// From the eye at +z the red sphere fills the view; half a turn round the origin (a drag across
// the whole window) the green one does. Emission only, so every pixel is pure red or pure green
// and a single red pixel in a green view is a leftover of the old view.
inline const char* kFlipScene =
    "#camera 0 0 5  0 0 -1  0 1 0  0.6\n"
    "#background 0 0 0\n"
    "#ambient 0 0 0\n"
    "#material_num 2\n"
    "#material 1 0 0  0 0 0  0 0 0  0 0 0  1  0 0 0  1  -1 !red!\n"
    "#material 0 1 0  0 0 0  0 0 0  0 0 0  1  0 0 0  1  -1 !green!\n"
    "#shape_sphere 0  0 0 3.5  1\n"
    "#shape_sphere 1  0 0 -3.5  1\n";

inline bool haveTool(const char* name) {
  return std::system((std::string("command -v ") + name + " >/dev/null 2>&1").c_str()) == 0;
}

inline void writeFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh directory per test, removed again on destruction.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) {
    path = fs::temp_directory_path() / ("raygrid_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// Runs a shell script under a private Xvfb with a 24-bit screen; returns the script's status.
// The timeout keeps a hung viewer from hanging the test suite.
inline int runUnderXvfb(const fs::path& script, int timeoutSeconds = 40) {
  // ctest runs tests in parallel: starting the search for a free display at a number taken
  // from the process id keeps two xvfb-run -a from racing for the same one.
  const int firstDisplay = 100 + int(::getpid() % 800);
  const std::string cmd = "timeout " + std::to_string(timeoutSeconds) + " xvfb-run -a -n " +
                          std::to_string(firstDisplay) + " -s '-screen 0 1024x768x24' sh '" + script.string() + "'";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct FrameRecord {
  int frame = 0;
  std::string file;
  int timeMs = 0;
  long generation = 0;
  long view = 0;
  bool finished = false;
  int width = 0, height = 0;
};

inline std::vector<FrameRecord> readIndex(const fs::path& dir) {
  std::vector<FrameRecord> frames;
  std::ifstream in(dir / "index.tsv");
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream s(line);
    FrameRecord r;
    long samplesDone = 0, samplesTotal = 0;
    int finished = 0;
    s >> r.frame >> r.file >> r.timeMs >> r.generation >> r.view >> samplesDone >> samplesTotal >> finished >>
        r.width >> r.height;
    r.finished = finished != 0;
    if (s) frames.push_back(r);
  }
  return frames;
}

struct ColourCount {
  int red = 0, green = 0, black = 0, other = 0;
};

// Classifies every pixel of a dumped frame: red (old view), green (new view), black (no sample
// yet) or anything else.
inline ColourCount countColours(const Image& img) {
  ColourCount c;
  for (const Color& p : img.pixels) {
    if (p.x > 0.5 && p.y < 0.1 && p.z < 0.1)
      ++c.red;
    else if (p.y > 0.5 && p.x < 0.1 && p.z < 0.1)
      ++c.green;
    else if (maxComponent(p) < 0.02)
      ++c.black;
    else
      ++c.other;
  }
  return c;
}

}  // namespace raygrid::viewertest
