#include "raygrid/viewer/frame_dump.h"

#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "raygrid/io/image_io.h"

namespace raygrid {

FrameDumper::FrameDumper(const std::string& dir) : m_dir(dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create frame directory '{}': {}", dir, ec.message()));
  const std::string indexPath = (std::filesystem::path(dir) / "index.tsv").string();
  m_index.open(indexPath, std::ios::trunc);
  if (!m_index) throw std::runtime_error(fmt::format("cannot write '{}'", indexPath));
  m_index << "frame\tfile\ttime_ms\tgeneration\tview\tsamples_done\tsamples_total\tfinished\twidth\theight"
             "\teye_x\teye_y\teye_z\tdir_x\tdir_y\tdir_z\n";
}

void FrameDumper::write(const Image& shown, const FrameInfo& info) {
  const std::string name = fmt::format("frame-{:06}.png", m_count);
  // saveImage clamps and rounds exactly like the window's conversion (toDisplayByte).
  saveImage(shown, (std::filesystem::path(m_dir) / name).string());
  const Vec3& e = info.camera.eye;
  const Vec3& d = info.camera.dir;
  m_index << fmt::format("{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{:.9g}\t{:.9g}\t{:.9g}\t{:.9g}\t{:.9g}\t{:.9g}\n",
                         m_count, name, info.timeMs, info.generation, info.view, info.samplesDone, info.samplesTotal,
                         info.finished ? 1 : 0, shown.width, shown.height, e.x, e.y, e.z, d.x, d.y, d.z);
  // Flushed per frame so that a test reading the index after a crash still sees every frame.
  m_index.flush();
  ++m_count;
}

}  // namespace raygrid
