#include "raygrid/io/ray_file_parser.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace raygrid {
namespace {

namespace fs = std::filesystem;

const char* dialectName(Dialect d) { return d == Dialect::Princeton ? "princeton" : "jhu"; }

bool startsWithNoCase(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[i])) != prefix[i]) return false;
  return true;
}

// Words only Rayshade uses: a scene that holds them is Rayshade whatever its extension.
bool isRayshadeWord(std::string_view w) { return w == "eyep" || w == "lookp"; }
// Words that open NFF's viewpoint block.
bool isNffWord(std::string_view w) { return w == "from" || w == "hither" || w == "resolution"; }

// Counts the numbers in front of a material's name token: the dialect is decided by it.
std::size_t numbersBeforeName(const std::vector<RayToken>& tokens, const RayCommand& cmd) {
  std::size_t n = 0;
  while (n < cmd.argCount && looksNumeric(tokens[cmd.firstArg + n].text)) ++n;
  return n;
}

}  // namespace

bool looksNumeric(std::string_view t) {
  if (t.empty()) return false;
  const char c = t[0];
  if ((c >= '0' && c <= '9') || c == '.' || c == '+' || c == '-') return true;
  return startsWithNoCase(t, "nan") || startsWithNoCase(t, "inf");
}

RayFileParser::RayFileParser(RayReadState& state, std::string path, Dialect inherited, bool topLevel)
    : m_state(state), m_scene(*state.scene), m_path(std::move(path)), m_topLevel(topLevel), m_inherited(inherited) {
  m_dir = fs::path(m_path).parent_path().string();
}

void RayFileParser::parse() {
  loadSource();
  rejectOtherFormats();
  chooseDialect();
  m_groups.push_back(Frame{});
  const auto& commands = m_lexer->commands();
  if (commands.empty() && m_topLevel)
    m_scene.warnings.push_back(formatLocated({m_path, 0, 0}, "warning", "the file holds no commands: empty scene"));
  for (m_commandIndex = 0; m_commandIndex < commands.size(); ++m_commandIndex) {
    const RayCommand& cmd = commands[m_commandIndex];
    m_current = &cmd;
    (this->*handlerFor(keywordOf(cmd).text))(cmd);
  }
  m_current = nullptr;
  settleGuessedDialect();
  finish();
}

void RayFileParser::loadSource() {
  std::error_code ec;
  if (fs::is_directory(m_path, ec)) failFile("is a directory, not a scene file");
  std::ifstream in(m_path, std::ios::binary);
  if (!in) failFile(fmt::format("cannot open: {}", std::strerror(errno)));
  std::string text;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size > 0) {
    text.resize(std::size_t(size));
    in.read(text.data(), size);
    text.resize(std::size_t(in.gcount()));
  }
  if (in.bad()) failFile("read error");
  m_lexer = std::make_unique<RayLexer>(std::move(text));
  m_tokens = &m_lexer->tokens();
}

void RayFileParser::rejectOtherFormats() {
  if (m_lexer->looksBinary()) failFile("binary data, not a .ray scene (a .ray file is text)");
  const std::size_t leading = m_lexer->leadingTokenCount();
  if (leading == 0) return;
  const auto& toks = *m_tokens;
  const RayToken& first = toks[0];
  if (first.text == "SBT-raytracer")
    fail(first,
         "this is an SBT-raytracer scene (the University of Washington CSE 457 format), not the .ray "
         "scene-graph format raygrid reads");
  for (std::size_t i = 0; i < leading; ++i)
    if (isRayshadeWord(toks[i].text))
      fail(toks[i], fmt::format("this is a Rayshade scene ('{}' is a Rayshade keyword), not a .ray scene-graph file",
                                toks[i].text));
  for (std::size_t i = 0; i < std::min<std::size_t>(leading, 64); ++i)
    if (isNffWord(toks[i].text))
      fail(toks[i], "this looks like an NFF scene; rename it to .nff, it is not a .ray scene-graph file");
  fail(first, fmt::format("expected a #command such as #camera or #shape_sphere, found '{}'", first.text));
}

void RayFileParser::chooseDialect() {
  if (m_state.forced != Dialect::Auto) {
    m_dialect = m_state.forced;
    m_dialectNote = fmt::format("dialect: {} (forced by option)", dialectName(m_dialect));
    return;
  }
  for (const RayCommand& cmd : m_lexer->commands()) {
    if (keywordOf(cmd).text != "#material") continue;
    const std::size_t n = numbersBeforeName(*m_tokens, cmd);
    if (n != 16 && n != 18) continue;  // reported when the command itself is read
    m_dialect = n == 16 ? Dialect::Princeton : Dialect::Jhu;
    m_dialectNote = fmt::format("dialect: {} (detected from {}-number #material at {}:{})", dialectName(m_dialect), n,
                                m_path, keywordOf(cmd).line);
    if (!m_state.shown) {
      m_state.shown = m_dialect;
      m_state.shownNote = fmt::format("{}-number #material at {}:{}", n, m_path, keywordOf(cmd).line);
    }
    return;
  }
  if (m_inherited != Dialect::Auto) {
    m_dialect = m_inherited;
    m_dialectNote = fmt::format("dialect: {} (inherited from the including file)", dialectName(m_dialect));
  } else {
    m_dialect = Dialect::Jhu;
    m_dialectGuessed = m_topLevel;
    m_dialectNote = "dialect: jhu (default: no #material to detect it from)";
  }
}

void RayFileParser::settleGuessedDialect() {
  if (!m_dialectGuessed) return;
  m_dialectGuessed = false;
  if (m_state.shown) {
    m_dialect = *m_state.shown;
    m_dialectNote = fmt::format("dialect: {} (detected from the {}, the first file that shows it)",
                                dialectName(m_dialect), m_state.shownNote);
  }
  if (!m_cameraCommand) return;
  m_current = m_cameraCommand;
  setCameraAngle(*m_cameraCommand);
  if (!m_state.shown)
    warn(keywordOf(*m_cameraCommand),
         "the angle ha was read as the full vertical angle (jhu) by guess: no file of the scene has a #material to "
         "show its dialect (--dialect princeton reads it as the half angle)");
  m_current = nullptr;
}

void RayFileParser::finish() {
  if (m_groups.size() > 1) {
    const RayToken at{{}, m_groups.back().line, 1, true};
    warn(at, fmt::format("{} group{} still open at the end of the file (innermost opened here); closed there",
                         m_groups.size() - 1, m_groups.size() > 2 ? "s" : ""));
  }
  auto check = [&](const DeclaredCount& c, std::size_t actual, const char* keyword, const char* noun) {
    if (!c.given || c.value == static_cast<long long>(actual)) return;
    m_scene.warnings.push_back(formatLocated(
        c.where, "warning", fmt::format("{}: says {}, but the file defines {} {}", keyword, c.value, actual, noun)));
  };
  check(m_lightNum, std::size_t(m_lightCount), "#light_num", "lights");
  check(m_materialNum, m_materials.size(), "#material_num", "materials");
  check(m_textureNum, m_textures.size(), "#texture_num", "textures");
  check(m_vertexNum, m_vertices.size(), "#vertex_num", "vertices");
  check(m_rayFileNum, m_rayFiles.size(), "#ray_file_num", "ray files");
}

RayFileParser::Handler RayFileParser::handlerFor(std::string_view keyword) {
  const auto& table = commandTable();
  const auto it = table.find(keyword);
  return it == table.end() ? &RayFileParser::onUnknown : it->second;
}

std::vector<std::string> RayFileParser::knownCommands() {
  std::vector<std::string> names;
  for (const auto& entry : commandTable()) names.emplace_back(entry.first);
  std::sort(names.begin(), names.end());  // ties in the suggestion go the same way every time
  return names;
}

const RayFileParser::CommandTable& RayFileParser::commandTable() {
  static const CommandTable kHandlers = {
      {"#camera", &RayFileParser::onCamera},
      {"#background", &RayFileParser::onBackground},
      {"#ambient", &RayFileParser::onAmbient},
      {"#light_num", &RayFileParser::onCount},
      {"#material_num", &RayFileParser::onCount},
      {"#texture_num", &RayFileParser::onCount},
      {"#vertex_num", &RayFileParser::onCount},
      {"#ray_file_num", &RayFileParser::onCount},
      {"#light_dir", &RayFileParser::onLightDir},
      {"#light_point", &RayFileParser::onLightPoint},
      {"#light_spot", &RayFileParser::onLightSpot},
      {"#texture", &RayFileParser::onTexture},
      {"#material", &RayFileParser::onMaterial},
      {"#vertex", &RayFileParser::onVertex},
      {"#ray_file", &RayFileParser::onRayFile},
      {"#shape_sphere", &RayFileParser::onSphere},
      {"#shape_triangle", &RayFileParser::onTriangle},
      {"#shape_box", &RayFileParser::onBox},
      {"#shape_cylinder", &RayFileParser::onCylinder},
      {"#shape_cone", &RayFileParser::onCone},
      {"#shape_plane", &RayFileParser::onPlane},
      {"#group_begin", &RayFileParser::onGroupBegin},
      {"#group_end", &RayFileParser::onGroupEnd},
      {"#ray_file_instance", &RayFileParser::onInstance},
      {"#joint_begin", &RayFileParser::onJointBegin},
      {"#joint_end", &RayFileParser::onGroupEnd},
      {"#key_file", &RayFileParser::onAnimationIgnored},
      {"#key_file_num", &RayFileParser::onAnimationIgnored},
  };
  return kHandlers;
}

SourceLocation RayFileParser::locate(const RayToken& at) const { return {m_path, at.line, at.column}; }

void RayFileParser::fail(const RayToken& at, const std::string& message) const {
  const std::string prefix = m_current ? std::string(keywordOf(*m_current).text) + ": " : std::string();
  std::vector<SourceLocation> chain(m_state.includedFrom.rbegin(), m_state.includedFrom.rend());
  throw SceneError(locate(at), prefix + message, m_lexer ? m_lexer->lineText(at.line) : std::string(),
                   std::move(chain));
}

void RayFileParser::failFile(const std::string& message) const {
  std::vector<SourceLocation> chain(m_state.includedFrom.rbegin(), m_state.includedFrom.rend());
  throw SceneError({m_path, 0, 0}, message, {}, std::move(chain));
}

void RayFileParser::warn(const RayToken& at, const std::string& message) {
  const std::string prefix = m_current ? std::string(keywordOf(*m_current).text) + ": " : std::string();
  m_scene.warnings.push_back(formatLocated(locate(at), "warning", prefix + message));
}

double RayFileParser::number(const RayToken& t) const {
  std::string_view s = t.text;
  // from_chars takes no '+' sign, which some writers emit.
  if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
  double value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec == std::errc::result_out_of_range) fail(t, fmt::format("number '{}' is out of range", t.text));
  if (ec != std::errc() || end != s.data() + s.size()) fail(t, fmt::format("malformed number '{}'", t.text));
  if (!std::isfinite(value)) fail(t, fmt::format("non-finite number '{}'", t.text));
  return value;
}

int RayFileParser::integer(const RayToken& t, double value, const char* what) const {
  if (value != std::floor(value) || std::abs(value) > 1e9)
    fail(t, fmt::format("{} must be an integer, found '{}'", what, t.text));
  return static_cast<int>(value);
}

const std::vector<double>& RayFileParser::numbers(const RayCommand& cmd) {
  m_numbers.clear();
  for (std::size_t i = 0; i < cmd.argCount; ++i) m_numbers.push_back(number(arg(cmd, i)));
  return m_numbers;
}

void RayFileParser::failCount(const RayCommand& cmd, const std::string& expected) const {
  const bool atEnd = m_commandIndex + 1 == m_lexer->commands().size();
  fail(keywordOf(cmd), fmt::format("expected {}, got {}{}", expected, cmd.argCount,
                                   atEnd && cmd.argCount > 0 ? " (the file ends here)" : ""));
}

void RayFileParser::expectCount(const RayCommand& cmd, std::size_t count, const char* usage) {
  if (cmd.argCount != count) failCount(cmd, fmt::format("{} numbers ({})", count, usage));
}

int RayFileParser::materialIndex(const RayCommand& cmd, double value) {
  const RayToken& at = arg(cmd, 0);
  const int m = integer(at, value, "material index");
  if (m == -1) return -1;
  if (m < 0 || std::size_t(m) >= m_materials.size())
    fail(keywordOf(cmd), fmt::format("material index {} out of range ({} materials defined; -1 is the default)", m,
                                     m_materials.size()));
  return m_materials[std::size_t(m)];
}

std::string RayFileParser::resolvePath(const RayToken& t) const {
  std::string_view name = t.text;
  if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
  const fs::path p{std::string(name)};
  if (p.is_absolute() || m_dir.empty()) return p.lexically_normal().string();
  return (fs::path(m_dir) / p).lexically_normal().string();
}

const RayToken& RayFileParser::singleWord(const RayCommand& cmd, const char* what) {
  if (cmd.argCount != 1) fail(keywordOf(cmd), fmt::format("expected 1 {}, got {} words", what, cmd.argCount));
  return arg(cmd, 0);
}

}  // namespace raygrid
