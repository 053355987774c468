// Writes what the viewer showed at each refresh as numbered PNGs plus one index line per frame
// (time, render generation, progress, camera), so that tests can check a flush frame by frame.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>

#include "raygrid/scene/image.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

struct FrameInfo {
  int timeMs = 0;                // since the first render was queued
  std::uint64_t generation = 0;  // Renderer's restart count when the frame was taken
  std::uint64_t view = 0;        // the viewer's own count of restarts (view, size, settings)
  std::uint64_t samplesDone = 0, samplesTotal = 0;
  bool finished = false;  // the snapshot holds every pass of its generation
  CameraDesc camera;
};

// index.tsv columns, tab-separated, one header line:
//   frame file time_ms generation view samples_done samples_total finished width height
//   eye_x eye_y eye_z dir_x dir_y dir_z
class FrameDumper {
 public:
  // Creates dir (and parents) if needed. Throws std::runtime_error when it cannot.
  explicit FrameDumper(const std::string& dir);
  // Writes frame-NNNNNN.png (the image exactly as displayed, 8-bit) and its index line.
  void write(const Image& shown, const FrameInfo& info);
  int framesWritten() const { return m_count; }

 private:
  std::string m_dir;
  std::ofstream m_index;
  int m_count = 0;
};

}  // namespace raygrid
