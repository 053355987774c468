// Timed input for the viewer without a person: a small line format parsed into primitive
// events (key down/up, mouse down/move/up, wheel, resize, quit) that replay through SDL.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace raygrid {

// One line per command, times in milliseconds since the first frame was queued:
//   120 key w              press and release a key (SDL key names; shift+g, esc, plus, …)
//   130 keydown w          hold a key down (SDL repeats are not simulated) …
//   400 keyup w            … and let it go
//   200 move 30 40         move the mouse to window pixel (30, 40)
//   300 drag left 10 10 60 10 [ms]   press at (10,10), move to (60,10) over ms (default 0),
//                                    release; buttons: left, middle, right
//   350 wheel 2            wheel notches (positive: away from the user, i.e. dolly in)
//   400 resize 256 256     resize the window to 256×256 pixels
//   900 quit               close the window
// '#' starts a comment; blank lines are skipped; times never decrease.
enum class ScriptEventType : std::uint8_t { KeyDown, KeyUp, MouseDown, MouseUp, MouseMove, Wheel, Resize, Quit };

enum class MouseButton : std::uint8_t { None, Left, Middle, Right };

struct ScriptEvent {
  int timeMs = 0;
  ScriptEventType type = ScriptEventType::Quit;
  std::string key;     // key events: lower-case name without modifiers ("g", "escape", "left")
  bool shift = false;  // key events: shift held
  bool ctrl = false;
  MouseButton button = MouseButton::None;  // mouse down/up; also the button held during moves
  int x = 0, y = 0;                        // mouse position in window pixels; resize: width, height
  int wheel = 0;                           // wheel notches
  int line = 0;                            // script line it came from, for messages
};

// Drags are expanded into this many moves per 100 ms of their duration (at least one move),
// so that a replayed drag looks like a hand-made one to the viewer.
inline constexpr int kDragMovesPer100Ms = 6;

// Parses a whole script. Throws std::runtime_error "name:line: message" on the first error.
std::vector<ScriptEvent> parseInputScript(std::string_view text, const std::string& name = "script");
std::vector<ScriptEvent> loadInputScript(const std::string& path);

// Plays events in time order: due(nowMs) returns the events whose time has come, once each.
class ScriptPlayer {
 public:
  ScriptPlayer() = default;
  explicit ScriptPlayer(std::vector<ScriptEvent> events) : m_events(std::move(events)) {}
  std::vector<ScriptEvent> due(int nowMs);
  bool finished() const { return m_next >= m_events.size(); }
  // Time of the next pending event, or -1 when none is left.
  int nextTimeMs() const { return finished() ? -1 : m_events[m_next].timeMs; }
  bool empty() const { return m_events.empty(); }

 private:
  std::vector<ScriptEvent> m_events;
  std::size_t m_next = 0;
};

}  // namespace raygrid
