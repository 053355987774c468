// The viewer's state and event handlers: one dispatch path for real SDL events and replayed
// script events, restarts of the renderer on every change, the timed refresh and the status line.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <fstream>
#include <future>
#include <memory>
#include <string>
#include <vector>

#include "raygrid/accel/world.h"
#include "raygrid/render/render_settings.h"
#include "raygrid/render/renderer.h"
#include "raygrid/scene/scene_desc.h"
#include "raygrid/viewer/camera_controller.h"
#include "raygrid/viewer/frame_dump.h"
#include "raygrid/viewer/input_script.h"
#include "raygrid/viewer/sdl_window.h"
#include "raygrid/viewer/viewer.h"

union SDL_Event;
struct SDL_KeyboardEvent;

namespace raygrid {

// loadInputScript, with every key name checked against SDL's (std::runtime_error "file:line").
std::vector<ScriptEvent> loadViewerScript(const std::string& path);

// 950, 12.3k, 4.56M, 1.20G: compact counts for the status line.
std::string humanCountText(double v);

class ViewerApp {
 public:
  // SDL video must be initialised; the world is moved in and owned for the renderer's life.
  // Throws std::runtime_error if the window, the frame directory or the script cannot be had.
  ViewerApp(const ViewerOptions& options, SceneDesc scene, World world);
  ~ViewerApp();
  ViewerApp(const ViewerApp&) = delete;
  ViewerApp& operator=(const ViewerApp&) = delete;

  // The event loop; returns the exit status (0 on a normal quit).
  int run();

 private:
  struct RebuildResult {
    bool ok = false;
    std::string message;
    double seconds = 0;
  };

  double nowMs() const;
  void dispatch(const SDL_Event& event);
  void onKey(const SDL_KeyboardEvent& key);
  void pushScriptEvents();
  void checkWindowSize();
  void applyPendingRestart();
  void refresh();
  // Copies the renderer's picture into m_shown if the current view has a whole one.
  void takePicture(const RenderProgress& progress);
  std::vector<std::string> statusFields(const RenderProgress& progress) const;
  void publishStatus(const RenderProgress& progress, const std::vector<std::string>& fields);
  double framesPerSecond() const;
  void startGridRebuild(bool finer);
  void finishGridRebuild();
  void changeSpp(bool more);
  void togglePause();
  void printCamera();
  void saveFilm();
  void showMessage(const std::string& text, double forMs = 3000);
  void viewChanged() { m_restartPending = true; }
  std::string gridText() const;
  void cycleMap();  // M: colour, cells, tests, normal (viewer_maps.cpp)
  // The picture kept in m_shown as shown: the colour, or the map's 8-bit view; sets m_mapLegend.
  Image shownImage();
  void playNextCamera();

  ViewerOptions m_options;
  SceneDesc m_scene;
  World m_world;
  CameraController m_controller;
  RenderSettings m_settings;
  std::unique_ptr<Renderer> m_renderer;
  std::unique_ptr<SdlWindow> m_window;
  std::unique_ptr<FrameDumper> m_dumper;
  ScriptPlayer m_script;
  bool m_scripted = false;

  std::chrono::steady_clock::time_point m_start;
  bool m_quit = false;
  bool m_restartPending = false;
  bool m_paused = false;
  bool m_showHelp = false;
  bool m_showOverlay = true;  // status bar drawn over the picture (I toggles)
  int m_dragButton = 0;       // SDL button held for orbit/pan, 0 when none
  int m_windowW = 0, m_windowH = 0;
  int m_scriptMouseX = 0, m_scriptMouseY = 0;
  std::uint64_t m_view = 0;  // restarts issued by this viewer
  std::uint64_t m_shownFinishedView = ~std::uint64_t(0);
  Image m_shown;                  // the picture in the window, kept until a new one is whole
  std::uint64_t m_shownView = 0;  // the view and renderer generation it belongs to
  std::uint64_t m_shownGeneration = 0;
  Aov m_shownAov = Aov::Color;  // what m_shown holds: the colour or a map's values
  double m_lastRestartMs = 0;
  double m_nextRefreshMs = 0;
  int m_refreshes = 0;
  std::deque<double> m_refreshTimes;  // of the last second, for frames per second
  double m_raysPerSecond = 0;         // of the last render that finished
  double m_samplesPerSecond = 0;
  std::uint64_t m_lastSamples = 0;
  std::uint64_t m_lastRays = 0;  // rays traced at the last rate measurement
  double m_lastSamplesMs = 0;
  double m_lastStatusPrintMs = -1e9;
  std::string m_message;
  std::string m_mapLegend;  // the counts' range while a count map is shown
  double m_messageUntilMs = 0;
  int m_saves = 0;
  GridResolution m_gridRes;
  std::size_t m_gridCells = 0;
  double m_gridSeconds = 0;
  bool m_rebuilding = false;
  GridResolution m_rebuildTarget;
  int m_queuedGridSteps = 0;  // G (+1) and Shift-G (−1) pressed during a rebuild
  double m_firstCompleteMs = -1;
  std::vector<CameraDesc> m_playback;  // --play: the path's cameras; m_played of them shown
  std::size_t m_played = 0;
  std::ofstream m_record;  // --record
  // Last: a pending rebuild is waited for before the world and renderer go away.
  std::future<RebuildResult> m_rebuild;
};

}  // namespace raygrid
