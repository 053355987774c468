#include "raygrid/viewer/viewer_app.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <SDL.h>
#include <fmt/format.h>

#include "raygrid/io/camera_path.h"
#include "raygrid/io/image_io.h"
#include "raygrid/render/camera.h"

namespace raygrid {

namespace {

// Longest sleep between two looks at the event queue and the renderer: the latency of a key or
// a drag, and how soon the refresh promised when a render completes follows it.
constexpr int kPollMs = 4;
constexpr double kGridStep = 1.26;
// Longest wait of a move for the current view's first coarse picture (applyPendingRestart).
constexpr double kPictureWaitMs = 100;  // per axis: about twice (or half) the cells per G press

int sdlButtonMask(MouseButton b) {
  switch (b) {
    case MouseButton::Left:
      return SDL_BUTTON_LMASK;
    case MouseButton::Middle:
      return SDL_BUTTON_MMASK;
    case MouseButton::Right:
      return SDL_BUTTON_RMASK;
    default:
      return 0;
  }
}

Uint8 sdlButton(MouseButton b) {
  switch (b) {
    case MouseButton::Middle:
      return SDL_BUTTON_MIDDLE;
    case MouseButton::Right:
      return SDL_BUTTON_RIGHT;
    default:
      return SDL_BUTTON_LEFT;
  }
}

SDL_Keycode keycodeOf(const ScriptEvent& e) { return SDL_GetKeyFromName(e.key.c_str()); }

GridResolution stepResolution(GridResolution r, bool finer) {
  auto step = [finer](int n) {
    if (finer) return std::max(n + 1, int(std::lround(n * kGridStep)));
    return std::max(1, std::min(n - 1, int(std::lround(n / kGridStep))));
  };
  return {step(r.nx), step(r.ny), step(r.nz)};
}

}  // namespace

std::vector<ScriptEvent> loadViewerScript(const std::string& path) {
  auto events = loadInputScript(path);
  // Unknown key names are refused before the window opens, not half way through a replay.
  for (const auto& e : events)
    if ((e.type == ScriptEventType::KeyDown || e.type == ScriptEventType::KeyUp) && keycodeOf(e) == SDLK_UNKNOWN)
      throw std::runtime_error(fmt::format("{}:{}: unknown key '{}'", path, e.line, e.key));
  return events;
}

std::string humanCountText(double v) {
  if (v >= 1e9) return fmt::format("{:.2f}G", v / 1e9);
  if (v >= 1e6) return fmt::format("{:.2f}M", v / 1e6);
  if (v >= 1e3) return fmt::format("{:.1f}k", v / 1e3);
  return fmt::format("{:.0f}", v);
}

ViewerApp::ViewerApp(const ViewerOptions& options, SceneDesc scene, World world)
    : m_options(options), m_scene(std::move(scene)), m_world(std::move(world)) {
  m_options.scale = std::max(m_options.scale, 1);
  m_options.refreshMs = std::max(m_options.refreshMs, 1);
  const Box bounds = m_world.bounds();
  m_settings = options.render;
  m_settings.width = std::max(m_settings.width, 1);
  m_settings.height = std::max(m_settings.height, 1);
  m_settings.spp = std::clamp(m_settings.spp, 1, kMaxSpp);
  if (!options.playPath.empty()) m_playback = readCameraPath(options.playPath, m_scene.dialect);
  const CameraDesc start = !m_playback.empty()
                               ? m_playback[m_played++]
                               : sceneCamera(m_scene, bounds, double(m_settings.width) / m_settings.height);
  const CameraDesc home = applyCameraOverrides(start, options.camera, bounds);
  if (!options.recordPath.empty()) {
    m_record.open(options.recordPath, std::ios::app);
    if (!m_record)
      throw std::runtime_error(fmt::format("cannot open '{}' to record the camera path", options.recordPath));
  }
  m_controller = CameraController(home, bounds);
  m_settings.previewPasses = true;  // a coarse picture first, of the colour or of the map
  m_gridRes = m_world.grid().resolution();
  m_gridCells = m_world.grid().cellCount();
  m_gridSeconds = m_world.grid().buildSeconds();

  if (!options.scriptPath.empty()) {
    m_script = ScriptPlayer(loadViewerScript(options.scriptPath));
    m_scripted = true;
  }
  if (!options.dumpDir.empty()) m_dumper = std::make_unique<FrameDumper>(options.dumpDir);

  m_windowW = m_settings.width * m_options.scale;
  m_windowH = m_settings.height * m_options.scale;
  m_window = std::make_unique<SdlWindow>("raygrid view", m_windowW, m_windowH);
  m_renderer = std::make_unique<Renderer>(m_world, m_settings);
}

ViewerApp::~ViewerApp() {
  if (m_rebuild.valid()) m_rebuild.wait();
  if (m_renderer) m_renderer->stop();
}

double ViewerApp::nowMs() const {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - m_start).count();
}

int ViewerApp::run() {
  // The first draw maps the window and sets up its surface; it happens before the clock starts
  // so that script times and timings count from a live window.
  m_window->present(Image(m_settings.width, m_settings.height), m_options.scale);
  m_start = std::chrono::steady_clock::now();
  m_renderer->start(Camera(m_controller.camera(), m_settings.width, m_settings.height));
  m_view = 1;
  while (!m_quit) {
    pushScriptEvents();
    const double now = nowMs();
    double wakeAt = m_nextRefreshMs;
    if (!m_script.finished()) wakeAt = std::min(wakeAt, double(m_script.nextTimeMs()));
    const int sleepMs = std::clamp(int(std::ceil(wakeAt - now)), 0, kPollMs);

    // Polling with short sleeps rather than SDL_WaitEventTimeout: on X11 that wait is woken by
    // an event SDL sends to the window over a second connection, which can reach the server
    // after the window is destroyed at quit; the BadWindow error then exits the process with 1.
    SDL_Event event;
    bool any = false;
    // Everything queued is handled before restarting, so a fast drag restarts once per batch.
    while (!m_quit && SDL_PollEvent(&event)) {
      dispatch(event);
      any = true;
    }
    if (m_quit) break;
    if (!any && sleepMs > 0) SDL_Delay(Uint32(sleepMs));
    checkWindowSize();
    if (m_rebuilding && m_rebuild.wait_for(std::chrono::seconds(0)) == std::future_status::ready) finishGridRebuild();
    applyPendingRestart();

    const RenderProgress progress = m_renderer->progress();
    const double t = nowMs();
    const bool completedUnshown = progress.finished && m_shownFinishedView != m_view;
    if (t >= m_nextRefreshMs || completedUnshown) {
      refresh();
      if (t >= m_nextRefreshMs) {
        m_nextRefreshMs += m_options.refreshMs;
        if (m_nextRefreshMs < t) m_nextRefreshMs = t + m_options.refreshMs;  // fell behind: no burst
      }
    }
  }
  if (m_rebuild.valid()) m_rebuild.wait();
  m_renderer->stop();
  if (m_scripted)
    fmt::print("summary refreshes={} seconds={:.3f} first_complete_ms={:.1f} views={}\n", m_refreshes, nowMs() / 1000.0,
               m_firstCompleteMs, m_view);
  std::fflush(stdout);
  return 0;
}

void ViewerApp::pushScriptEvents() {
  if (m_script.finished()) return;
  for (const ScriptEvent& e : m_script.due(int(nowMs()))) {
    SDL_Event ev;
    SDL_zero(ev);
    switch (e.type) {
      case ScriptEventType::KeyDown:
      case ScriptEventType::KeyUp:
        ev.type = e.type == ScriptEventType::KeyDown ? SDL_KEYDOWN : SDL_KEYUP;
        ev.key.windowID = m_window->id();
        ev.key.state = e.type == ScriptEventType::KeyDown ? SDL_PRESSED : SDL_RELEASED;
        ev.key.keysym.sym = keycodeOf(e);
        ev.key.keysym.scancode = SDL_GetScancodeFromKey(ev.key.keysym.sym);
        ev.key.keysym.mod = Uint16((e.shift ? KMOD_LSHIFT : 0) | (e.ctrl ? KMOD_LCTRL : 0));
        break;
      case ScriptEventType::MouseDown:
      case ScriptEventType::MouseUp:
        ev.type = e.type == ScriptEventType::MouseDown ? SDL_MOUSEBUTTONDOWN : SDL_MOUSEBUTTONUP;
        ev.button.windowID = m_window->id();
        ev.button.button = sdlButton(e.button);
        ev.button.state = e.type == ScriptEventType::MouseDown ? SDL_PRESSED : SDL_RELEASED;
        ev.button.clicks = 1;
        ev.button.x = e.x;
        ev.button.y = e.y;
        m_scriptMouseX = e.x;
        m_scriptMouseY = e.y;
        break;
      case ScriptEventType::MouseMove:
        ev.type = SDL_MOUSEMOTION;
        ev.motion.windowID = m_window->id();
        ev.motion.state = Uint32(sdlButtonMask(e.button));
        ev.motion.x = e.x;
        ev.motion.y = e.y;
        ev.motion.xrel = e.x - m_scriptMouseX;
        ev.motion.yrel = e.y - m_scriptMouseY;
        m_scriptMouseX = e.x;
        m_scriptMouseY = e.y;
        break;
      case ScriptEventType::Wheel:
        ev.type = SDL_MOUSEWHEEL;
        ev.wheel.windowID = m_window->id();
        ev.wheel.y = e.wheel;
        ev.wheel.direction = SDL_MOUSEWHEEL_NORMAL;
        break;
      case ScriptEventType::Resize:
        // A real resize through the window system: its events come back like a user's would.
        m_window->setSize(e.x, e.y);
        continue;
      case ScriptEventType::Quit:
        ev.type = SDL_QUIT;
        break;
    }
    SDL_PushEvent(&ev);
  }
}

void ViewerApp::dispatch(const SDL_Event& event) {
  switch (event.type) {
    case SDL_QUIT:
      m_quit = true;
      break;
    case SDL_WINDOWEVENT:
      if (event.window.event == SDL_WINDOWEVENT_CLOSE) m_quit = true;
      if (event.window.event == SDL_WINDOWEVENT_SIZE_CHANGED || event.window.event == SDL_WINDOWEVENT_RESIZED)
        checkWindowSize();
      if (event.window.event == SDL_WINDOWEVENT_EXPOSED) m_nextRefreshMs = 0;  // redraw now
      break;
    case SDL_KEYDOWN:
      onKey(event.key);
      break;
    case SDL_MOUSEBUTTONDOWN:
      if (event.button.button == SDL_BUTTON_LEFT || event.button.button == SDL_BUTTON_RIGHT ||
          event.button.button == SDL_BUTTON_MIDDLE)
        m_dragButton = event.button.button;
      break;
    case SDL_MOUSEBUTTONUP:
      if (event.button.button == m_dragButton) m_dragButton = 0;
      break;
    case SDL_MOUSEMOTION:
      if (m_dragButton == 0 || (event.motion.xrel == 0 && event.motion.yrel == 0)) break;
      if (m_dragButton == SDL_BUTTON_LEFT)
        m_controller.orbit(event.motion.xrel, event.motion.yrel, m_windowW, m_windowH);
      else
        m_controller.pan(event.motion.xrel, event.motion.yrel, m_windowH);
      viewChanged();
      break;
    case SDL_MOUSEWHEEL: {
      const int notches = event.wheel.direction == SDL_MOUSEWHEEL_FLIPPED ? -event.wheel.y : event.wheel.y;
      if (notches != 0) {
        m_controller.dolly(notches);
        viewChanged();
      }
      break;
    }
    default:
      break;
  }
}

void ViewerApp::onKey(const SDL_KeyboardEvent& key) {
  const bool shift = (key.keysym.mod & KMOD_SHIFT) != 0;
  const bool ctrl = (key.keysym.mod & KMOD_CTRL) != 0;
  auto fly = [this](double f, double r, double u) {
    m_controller.fly(f, r, u);
    viewChanged();
  };
  auto look = [this](double yaw, double pitch) {
    m_controller.look(yaw, pitch);
    viewChanged();
  };
  const double step = CameraController::kLookStep;
  switch (key.keysym.sym) {
    case SDLK_ESCAPE:
      m_quit = true;
      break;
    case SDLK_w:
      fly(1, 0, 0);
      break;
    case SDLK_s:
      if (shift || ctrl)
        saveFilm();  // plain S belongs to flying backwards
      else
        fly(-1, 0, 0);
      break;
    case SDLK_a:
      fly(0, -1, 0);
      break;
    case SDLK_d:
      fly(0, 1, 0);
      break;
    case SDLK_e:
      fly(0, 0, 1);
      break;
    case SDLK_q:
      fly(0, 0, -1);
      break;
    case SDLK_LEFT:
      look(step, 0);
      break;
    case SDLK_RIGHT:
      look(-step, 0);
      break;
    case SDLK_UP:
      look(0, step);
      break;
    case SDLK_DOWN:
      look(0, -step);
      break;
    case SDLK_PLUS:
    case SDLK_EQUALS:
    case SDLK_KP_PLUS:
      m_controller.faster();
      showMessage(fmt::format("speed {:.4g}", m_controller.speed()));
      break;
    case SDLK_MINUS:
    case SDLK_KP_MINUS:
      m_controller.slower();
      showMessage(fmt::format("speed {:.4g}", m_controller.speed()));
      break;
    case SDLK_r:
      m_controller.reset();
      viewChanged();
      break;
    case SDLK_f:
      m_controller.frameAll(m_world.bounds(), double(m_settings.width) / m_settings.height);
      viewChanged();
      break;
    case SDLK_g:
      startGridRebuild(!shift);
      break;
    case SDLK_LEFTBRACKET:
      changeSpp(false);
      break;
    case SDLK_RIGHTBRACKET:
      changeSpp(true);
      break;
    case SDLK_l:
      m_settings.softShadows = !m_settings.softShadows;
      showMessage(m_settings.softShadows ? "soft shadows on" : "soft shadows off");
      viewChanged();
      break;
    case SDLK_o:
      m_settings.glossy = !m_settings.glossy;
      showMessage(m_settings.glossy ? "gloss on" : "gloss off");
      viewChanged();
      break;
    case SDLK_m:
      cycleMap();
      break;
    case SDLK_p:
      togglePause();
      break;
    case SDLK_c:
      printCamera();
      break;
    case SDLK_i:
      m_showOverlay = !m_showOverlay;
      break;
    case SDLK_h:
      m_showHelp = !m_showHelp;
      m_nextRefreshMs = 0;  // show or hide the box now, not at the next tick
      if (m_showHelp) fmt::print("{}", viewerHelpText());
      std::fflush(stdout);
      break;
    default:
      break;
  }
}

void ViewerApp::checkWindowSize() {
  int w = 0, h = 0;
  m_window->size(w, h);
  if (w <= 0 || h <= 0 || (w == m_windowW && h == m_windowH)) return;
  m_windowW = w;
  m_windowH = h;
  m_settings.width = std::max(1, w / m_options.scale);
  m_settings.height = std::max(1, h / m_options.scale);
  viewChanged();
}

void ViewerApp::applyPendingRestart() {
  if (!m_restartPending || m_rebuilding || m_paused) return;
  // Every view gets its first coarse picture (a few ms) before the next move replaces it, so a
  // steady drag still shows a new picture at every refresh; one that has none after
  // kPictureWaitMs (a stopped renderer, a huge film) is replaced all the same.
  const RenderProgress p = m_renderer->progress();
  if (p.firstPictureMs < 0 && !p.finished && nowMs() - m_lastRestartMs < kPictureWaitMs) return;
  takePicture(p);  // the view's picture is kept for the next refresh before its film is cleared
  m_restartPending = false;
  m_lastRestartMs = nowMs();
  m_renderer->restart(Camera(m_controller.camera(), m_settings.width, m_settings.height), m_settings);
  ++m_view;
  m_lastSamples = 0;
  m_lastRays = 0;
  m_lastSamplesMs = nowMs();
}

void ViewerApp::changeSpp(bool more) {
  m_settings.spp = std::clamp(more ? m_settings.spp * 2 : m_settings.spp / 2, 1, kMaxSpp);
  showMessage(fmt::format("{} samples per pixel", m_settings.spp));
  viewChanged();
}

void ViewerApp::togglePause() {
  m_paused = !m_paused;
  // The renderer holds its workers and goes on where it was; a move made while paused is
  // applied on resume.
  if (m_paused) {
    m_renderer->pause();
  } else {
    m_renderer->resume();
    applyPendingRestart();
  }
  showMessage(m_paused ? "paused" : "resumed");
}

void ViewerApp::startGridRebuild(bool finer) {
  if (m_rebuilding) {
    m_queuedGridSteps += finer ? 1 : -1;  // taken up when the running rebuild is done
    return;
  }
  if (m_world.triangles().empty() && m_world.spheres().empty()) {
    showMessage("no triangles or spheres: there is no grid to change");
    return;
  }
  m_rebuildTarget = stepResolution(m_gridRes, finer);
  if (m_rebuildTarget.nx == m_gridRes.nx && m_rebuildTarget.ny == m_gridRes.ny && m_rebuildTarget.nz == m_gridRes.nz) {
    showMessage(fmt::format("grid {} is already the coarsest", m_gridRes.str()));
    return;
  }
  // The world may not change under running workers; the old image stays on screen meanwhile.
  m_renderer->stop();
  m_rebuilding = true;
  showMessage(fmt::format("building grid {}...", m_rebuildTarget.str()), 1e12);
  World* world = &m_world;
  GridSettings target = m_options.grid;  // the densities and memory limit the viewer started with
  target.resolution = m_rebuildTarget;
  m_rebuild = std::async(std::launch::async, [world, target] {
    RebuildResult r;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      world->rebuildGrid(target);
      r.ok = true;
    } catch (const std::exception& e) {
      r.message = e.what();  // the old grid stays valid
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  });
}

void ViewerApp::finishGridRebuild() {
  const RebuildResult r = m_rebuild.get();
  m_rebuilding = false;
  m_gridRes = m_world.grid().resolution();
  m_gridCells = m_world.grid().cellCount();
  m_gridSeconds = r.seconds;
  m_renderer->setWorld(m_world);
  const std::string text =
      r.ok ? fmt::format("grid {} = {} cells, built in {:.3f} s", m_gridRes.str(), m_gridCells, r.seconds)
           : fmt::format("grid {} refused: {}", m_rebuildTarget.str(), r.message);
  fmt::print("{}\n", text);
  std::fflush(stdout);
  showMessage(text, 5000);
  viewChanged();
  if (m_queuedGridSteps != 0) {
    const bool finer = m_queuedGridSteps > 0;
    m_queuedGridSteps += finer ? -1 : 1;
    startGridRebuild(finer);
  }
}

void ViewerApp::playNextCamera() {
  if (m_played >= m_playback.size()) return;
  m_controller = CameraController(applyCameraOverrides(m_playback[m_played++], m_options.camera, m_world.bounds()),
                                  m_world.bounds());
  viewChanged();
}

void ViewerApp::printCamera() {
  const CameraDesc c = m_controller.camera();
  // The file's own convention, so that the line can be pasted back into the scene.
  const double ha = m_scene.dialect == Dialect::Jhu ? 2 * c.halfAngle : c.halfAngle;
  const std::string line =
      fmt::format("#camera {:.6g} {:.6g} {:.6g}  {:.6g} {:.6g} {:.6g}  {:.6g} {:.6g} {:.6g}  {:.6g}{}\n", c.eye.x,
                  c.eye.y, c.eye.z, c.dir.x, c.dir.y, c.dir.z, c.up.x, c.up.y, c.up.z, ha,
                  c.lensRadius > 0 ? fmt::format("  {:.6g} {:.6g}", c.lensRadius, c.focusDistance) : std::string());
  fmt::print("{}", line);
  if (m_record.is_open()) m_record << line << std::flush;
  std::fflush(stdout);
}

void ViewerApp::saveFilm() {
  const std::string stem =
      std::filesystem::path(m_scene.sourcePath.empty() ? m_options.scenePath : m_scene.sourcePath).stem().string();
  const std::string path = fmt::format("{}-view-{:03}.png", stem.empty() ? "raygrid" : stem, ++m_saves);
  try {
    saveImage(shownImage(), path);  // as shown: the map too
    const RenderProgress p = m_renderer->progress();
    const std::string text = fmt::format("saved {} ({}x{}, {}/{} samples)", path, m_settings.width, m_settings.height,
                                         p.samplesDone, p.samplesTotal);
    fmt::print("{}\n", text);
    showMessage(text);
  } catch (const std::exception& e) {
    fmt::print(stderr, "raygrid view: {}\n", e.what());
    showMessage("save failed");
  }
  std::fflush(stdout);
}

void ViewerApp::showMessage(const std::string& text, double forMs) {
  m_message = text;
  m_messageUntilMs = nowMs() + forMs;
}

}  // namespace raygrid
