// ViewerApp's timed refresh: the snapshot shown in the window with its overlay, the dumped
// frame, frames per second, rays per second and the status line (window title, overlay, and
// stdout when scripted).
#include <algorithm>
#include <cstdio>
#include <sstream>

#include <fmt/format.h>

#include "raygrid/viewer/viewer_app.h"

namespace raygrid {

namespace {

std::vector<std::string> helpLines() {
  std::vector<std::string> lines;
  std::istringstream in(viewerHelpText());
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) lines.push_back(l);
  return lines;
}

std::string joined(const std::vector<std::string>& fields, const char* separator) {
  std::string s;
  for (const auto& f : fields) s += (s.empty() ? "" : separator) + f;
  return s;
}

}  // namespace

void ViewerApp::takePicture(const RenderProgress& progress) {
  // The old picture stays until the new view has a whole one (its first coarse pass), even
  // across a resize (drawn at its own size meanwhile): a half-drawn or black frame is never
  // shown, and before the first picture the window shows only its background.
  if (progress.firstPictureMs < 0 && !progress.finished) return;
  m_renderer->updateSnapshot(m_shown);
  m_shownAov = m_renderer->settings().aov;
  m_shownView = m_view;
  m_shownGeneration = progress.generation;
}

void ViewerApp::refresh() {
  // Progress is read before the snapshot: a frame marked finished then really holds every pass.
  const RenderProgress progress = m_renderer->progress();
  takePicture(progress);
  const Image shown = shownImage();
  const double t = nowMs();
  ++m_refreshes;
  m_refreshTimes.push_back(t);
  while (!m_refreshTimes.empty() && m_refreshTimes.front() < t - 1000) m_refreshTimes.pop_front();

  if (progress.finished && m_shownFinishedView != m_view) {
    m_shownFinishedView = m_view;
    if (m_firstCompleteMs < 0) m_firstCompleteMs = t;
    playNextCamera();  // --play: the next camera once this one is complete on screen
  }
  // Samples per second over the time since the view started or since the last measurement.
  if (t - m_lastSamplesMs >= 250 || progress.finished) {
    if (progress.samplesDone >= m_lastSamples && t > m_lastSamplesMs && !progress.finished) {
      m_samplesPerSecond = double(progress.samplesDone - m_lastSamples) / ((t - m_lastSamplesMs) / 1000.0);
      m_raysPerSecond = double(progress.raysTraced - m_lastRays) / ((t - m_lastSamplesMs) / 1000.0);
    }
    m_lastSamples = progress.samplesDone;
    m_lastRays = progress.raysTraced;
    m_lastSamplesMs = t;
  }

  const std::vector<std::string> fields = statusFields(progress);
  WindowOverlay overlay;
  if (m_showOverlay) overlay.status = fields;
  if (m_showHelp) overlay.help = helpLines();
  m_window->present(shown, m_options.scale, overlay);

  if (m_dumper && !m_shown.empty()) {
    FrameInfo info;
    info.timeMs = int(t);
    info.generation = m_shownGeneration;  // of the picture shown, which may be the previous view's
    info.view = m_shownView;
    info.samplesDone = progress.samplesDone;
    info.samplesTotal = progress.samplesTotal;
    info.finished = progress.finished;
    info.camera = m_controller.camera();
    m_dumper->write(shown, info);
  }
  publishStatus(progress, fields);
}

std::string ViewerApp::gridText() const {
  return fmt::format("grid {} ({} cells, {:.2f} s)", m_gridRes.str(), m_gridCells, m_gridSeconds);
}

double ViewerApp::framesPerSecond() const {
  if (m_refreshTimes.size() < 2) return 0;
  return (m_refreshTimes.size() - 1) * 1000.0 / std::max(m_refreshTimes.back() - m_refreshTimes.front(), 1.0);
}

std::vector<std::string> ViewerApp::statusFields(const RenderProgress& p) const {
  const char* state = p.finished ? "done" : (m_paused ? "paused" : (m_rebuilding ? "rebuilding" : "rendering"));
  std::vector<std::string> f{
      fmt::format("{}x{} {}", m_settings.width, m_settings.height, state),
      fmt::format("{}/{} samples, pass {}/{}", humanCountText(double(p.samplesDone)),
                  humanCountText(double(p.samplesTotal)), p.passesDone, p.passesTotal),
      fmt::format("{} samples/s", humanCountText(m_samplesPerSecond)),
      fmt::format("{} rays/s", humanCountText(m_raysPerSecond)),
      gridText(),
      fmt::format("{:.1f} fps", framesPerSecond()),
      fmt::format("spp {}", m_settings.spp),
  };
  if (!m_mapLegend.empty()) f.push_back(m_mapLegend);
  if (nowMs() < m_messageUntilMs) f.push_back(m_message);
  return f;
}

void ViewerApp::publishStatus(const RenderProgress& p, const std::vector<std::string>& fields) {
  if (m_showHelp) {
    m_window->setTitle(
        "raygrid view keys: L-drag orbit, R/M-drag pan, wheel dolly, WASDQE fly, arrows look, +/- speed, "
        "R reset, F frame all, G/Shift-G grid, [ ] spp, L shadows, O gloss, M maps, P pause, C camera, "
        "Shift-S save, I overlay, H help, Esc quit");
  } else {
    m_window->setTitle("raygrid view | " + joined(fields, " | "));
  }
  if (m_scripted) {
    fmt::print(
        "status t_ms={:.0f} view={} generation={} samples={}/{} passes={}/{} finished={} samples_per_s={:.0f} "
        "rays_per_s={:.0f} grid={} cells={} fps={:.1f} spp={} previews={}/{} first_picture_ms={:.1f} "
        "shown_view={}\n",
        nowMs(), m_view, p.generation, p.samplesDone, p.samplesTotal, p.passesDone, p.passesTotal, p.finished ? 1 : 0,
        m_samplesPerSecond, m_raysPerSecond, m_gridRes.str(), m_gridCells, framesPerSecond(), m_settings.spp,
        p.previewsDone, p.previewsTotal, p.firstPictureMs, m_shownView);
    std::fflush(stdout);
  }
}

}  // namespace raygrid
