#include "raygrid/viewer/input_script.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

namespace raygrid {

namespace {

std::vector<std::string_view> splitWords(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    std::size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

class LineParser {
 public:
  LineParser(const std::string& name, int line) : m_name(name), m_line(line) {}

  [[noreturn]] void fail(const std::string& message) const {
    throw std::runtime_error(fmt::format("{}:{}: {}", m_name, m_line, message));
  }

  int integer(std::string_view word, const char* what) const {
    int value = 0;
    const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
    if (ec != std::errc{} || end != word.data() + word.size())
      fail(fmt::format("expected an integer {}, got '{}'", what, word));
    return value;
  }

  void expectCount(const std::vector<std::string_view>& w, std::size_t lo, std::size_t hi, const char* usage) const {
    if (w.size() < lo || w.size() > hi) fail(fmt::format("usage: {}", usage));
  }

  // "shift+g", "G" (shift implied), "ctrl+s", aliases esc/plus/minus/lbracket/rbracket.
  void key(std::string_view word, ScriptEvent& e) const {
    std::string name(word);
    for (;;) {
      const std::string l = lower(name);
      if (l.rfind("shift+", 0) == 0 && l.size() > 6) {
        e.shift = true;
        name = name.substr(6);
      } else if (l.rfind("ctrl+", 0) == 0 && l.size() > 5) {
        e.ctrl = true;
        name = name.substr(5);
      } else {
        break;
      }
    }
    if (name.size() == 1 && std::isupper(static_cast<unsigned char>(name[0]))) e.shift = true;
    name = lower(name);
    if (name == "esc") name = "escape";
    if (name == "plus") name = "+";
    if (name == "minus") name = "-";
    if (name == "lbracket") name = "[";
    if (name == "rbracket") name = "]";
    if (name.empty()) fail("empty key name");
    e.key = name;
  }

  MouseButton button(std::string_view word) const {
    const std::string b = lower(word);
    if (b == "left") return MouseButton::Left;
    if (b == "middle") return MouseButton::Middle;
    if (b == "right") return MouseButton::Right;
    fail(fmt::format("unknown mouse button '{}' (left, middle, right)", word));
  }

 private:
  const std::string& m_name;
  int m_line;
};

void appendDrag(const LineParser& p, const std::vector<std::string_view>& w, ScriptEvent base,
                std::vector<ScriptEvent>& out) {
  p.expectCount(w, 7, 8, "TIME drag BUTTON X0 Y0 X1 Y1 [MS]");
  base.button = p.button(w[2]);
  const int x0 = p.integer(w[3], "x0"), y0 = p.integer(w[4], "y0");
  const int x1 = p.integer(w[5], "x1"), y1 = p.integer(w[6], "y1");
  const int duration = w.size() == 8 ? p.integer(w[7], "duration") : 0;
  if (duration < 0) p.fail("a drag's duration cannot be negative");
  const int moves = std::max(1, duration * kDragMovesPer100Ms / 100);

  ScriptEvent e = base;
  e.type = ScriptEventType::MouseDown;
  e.x = x0;
  e.y = y0;
  out.push_back(e);
  for (int i = 1; i <= moves; ++i) {
    e.type = ScriptEventType::MouseMove;
    e.timeMs = base.timeMs + duration * i / moves;
    e.x = x0 + (x1 - x0) * i / moves;
    e.y = y0 + (y1 - y0) * i / moves;
    out.push_back(e);
  }
  e.type = ScriptEventType::MouseUp;
  out.push_back(e);
}

}  // namespace

std::vector<ScriptEvent> parseInputScript(std::string_view text, const std::string& name) {
  std::vector<ScriptEvent> events;
  int lineNo = 0;
  int lastTime = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t eol = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++lineNo;
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    const auto w = splitWords(line);
    if (w.empty()) continue;

    const LineParser p(name, lineNo);
    if (w.size() < 2) p.fail("expected 'TIME COMMAND ...'");
    ScriptEvent e;
    e.line = lineNo;
    e.timeMs = p.integer(w[0], "time in ms");
    if (e.timeMs < 0) p.fail("times cannot be negative");
    if (e.timeMs < lastTime)
      p.fail(fmt::format("time {} ms is before the previous command's {} ms", e.timeMs, lastTime));
    lastTime = e.timeMs;

    const std::string cmd = lower(w[1]);
    if (cmd == "key" || cmd == "keydown" || cmd == "keyup") {
      p.expectCount(w, 3, 3, "TIME key NAME");
      p.key(w[2], e);
      e.type = cmd == "keyup" ? ScriptEventType::KeyUp : ScriptEventType::KeyDown;
      events.push_back(e);
      if (cmd == "key") {
        e.type = ScriptEventType::KeyUp;
        events.push_back(e);
      }
    } else if (cmd == "move") {
      p.expectCount(w, 4, 4, "TIME move X Y");
      e.type = ScriptEventType::MouseMove;
      e.x = p.integer(w[2], "x");
      e.y = p.integer(w[3], "y");
      events.push_back(e);
    } else if (cmd == "drag") {
      appendDrag(p, w, e, events);
      lastTime = events.back().timeMs;
    } else if (cmd == "wheel") {
      p.expectCount(w, 3, 3, "TIME wheel NOTCHES");
      e.type = ScriptEventType::Wheel;
      e.wheel = p.integer(w[2], "number of notches");
      events.push_back(e);
    } else if (cmd == "resize") {
      p.expectCount(w, 4, 4, "TIME resize WIDTH HEIGHT");
      e.type = ScriptEventType::Resize;
      e.x = p.integer(w[2], "width");
      e.y = p.integer(w[3], "height");
      if (e.x < 1 || e.y < 1) p.fail("a window needs at least 1×1 pixels");
      events.push_back(e);
    } else if (cmd == "quit") {
      p.expectCount(w, 2, 2, "TIME quit");
      e.type = ScriptEventType::Quit;
      events.push_back(e);
    } else {
      p.fail(fmt::format("unknown command '{}' (key, keydown, keyup, move, drag, wheel, resize, quit)", w[1]));
    }
  }
  return events;
}

std::vector<ScriptEvent> loadInputScript(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("cannot open input script '{}'", path));
  std::ostringstream text;
  text << in.rdbuf();
  return parseInputScript(text.str(), path);
}

std::vector<ScriptEvent> ScriptPlayer::due(int nowMs) {
  std::vector<ScriptEvent> out;
  while (m_next < m_events.size() && m_events[m_next].timeMs <= nowMs) out.push_back(m_events[m_next++]);
  return out;
}

}  // namespace raygrid
