// ViewerApp's timed refresh: the snapshot shown in the window, the dumped frame, frames per
// second, rays per second and the status line (window title, and stdout when scripted).
#include <cstdio>

#include <fmt/format.h>

#include "raygrid/viewer/viewer_app.h"

namespace raygrid {

void ViewerApp::refresh() {
  // Progress is read before the snapshot: a frame marked finished then really holds every pass.
  const RenderProgress progress = m_renderer->progress();
  const Image shown = m_renderer->snapshot();
  m_window->present(shown, m_options.scale);
  const double t = nowMs();
  ++m_refreshes;

  if (progress.finished && m_shownFinishedView != m_view) {
    m_shownFinishedView = m_view;
    if (m_firstCompleteMs < 0) m_firstCompleteMs = t;
    const RenderStats stats = m_renderer->stats();
    if (stats.seconds > 0) m_raysPerSecond = double(stats.totalRays()) / stats.seconds;
  }
  if (m_dumper) {
    FrameInfo info;
    info.timeMs = int(t);
    info.generation = progress.generation;
    info.view = m_view;
    info.samplesDone = progress.samplesDone;
    info.samplesTotal = progress.samplesTotal;
    info.finished = progress.finished;
    info.camera = m_controller.camera();
    m_dumper->write(shown, info);
  }

  m_refreshTimes.push_back(t);
  while (!m_refreshTimes.empty() && m_refreshTimes.front() < t - 1000) m_refreshTimes.pop_front();
  // Samples per second over the time since the view started or since the last measurement.
  if (t - m_lastSamplesMs >= 250 || progress.finished) {
    if (progress.samplesDone >= m_lastSamples && t > m_lastSamplesMs && !progress.finished)
      m_samplesPerSecond = double(progress.samplesDone - m_lastSamples) / ((t - m_lastSamplesMs) / 1000.0);
    m_lastSamples = progress.samplesDone;
    m_lastSamplesMs = t;
  }
  updateStatus(progress);
}

std::string ViewerApp::gridText() const {
  return fmt::format("grid {} ({} cells, {:.2f} s)", m_gridRes.str(), m_gridCells, m_gridSeconds);
}

void ViewerApp::updateStatus(const RenderProgress& p) {
  const double t = nowMs();
  const double fps = m_refreshTimes.size() > 1
                         ? (m_refreshTimes.size() - 1) * 1000.0 / std::max(m_refreshTimes.back() - m_refreshTimes.front(), 1.0)
                         : 0.0;
  std::string state = p.finished ? "done" : (m_paused ? "paused" : (m_rebuilding ? "rebuilding" : "rendering"));
  std::string title;
  if (m_showHelp) {
    title = "raygrid view keys: L-drag orbit, R/M-drag pan, wheel dolly, WASDQE fly, arrows look, +/- speed, "
            "R reset, F frame all, G/Shift-G grid, [ ] spp, L shadows, O gloss, P pause, C camera, "
            "Shift-S save, H help, Esc quit";
  } else {
    title = fmt::format("raygrid view | {}x{} {} | {}/{} samples, pass {}/{} | {} samples/s | {} rays/s | {} | "
                        "{:.1f} fps | spp {}",
                        m_settings.width, m_settings.height, state, humanCountText(double(p.samplesDone)),
                        humanCountText(double(p.samplesTotal)), p.passesDone, p.passesTotal,
                        humanCountText(m_samplesPerSecond), humanCountText(m_raysPerSecond), gridText(), fps,
                        m_settings.spp);
    if (t < m_messageUntilMs) title += " | " + m_message;
  }
  m_window->setTitle(title);
  if (m_scripted) {
    fmt::print("status t_ms={:.0f} view={} generation={} samples={}/{} passes={}/{} finished={} samples_per_s={:.0f} "
               "rays_per_s={:.0f} grid={} cells={} fps={:.1f} spp={}\n",
               t, m_view, p.generation, p.samplesDone, p.samplesTotal, p.passesDone, p.passesTotal, p.finished ? 1 : 0,
               m_samplesPerSecond, m_raysPerSecond, m_gridRes.str(), m_gridCells, fps, m_settings.spp);
    std::fflush(stdout);
  }
}

}  // namespace raygrid
