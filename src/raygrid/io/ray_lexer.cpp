#include "raygrid/io/ray_lexer.h"

#include <algorithm>
#include <cctype>

namespace raygrid {
namespace {

constexpr std::size_t kBinaryProbeBytes = 4096;
constexpr std::size_t kMaxShownLine = 200;

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }
bool isAsciiLetter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }

}  // namespace

RayLexer::RayLexer(std::string source) : m_source(std::move(source)) {
  const std::size_t probe = std::min(m_source.size(), kBinaryProbeBytes);
  m_binary = m_source.find('\0') < probe;
  tokenize();
  groupCommands();
}

void RayLexer::tokenize() {
  const std::string& s = m_source;
  const std::size_t n = s.size();
  std::size_t i = 0;
  // A UTF-8 byte-order mark is an editor's artefact, not a token.
  if (n >= 3 && s.compare(0, 3, "\xEF\xBB\xBF") == 0) i = 3;
  int line = 1;
  std::size_t lineStart = 0;
  m_lineStarts.push_back(0);

  auto atComment = [&](std::size_t k) { return k + 1 < n && s[k] == '/' && s[k + 1] == '/'; };
  // Concatenated files ("#group_end#material_num", a file that lacked its final newline) are
  // split at a '#' that begins a word, so a keyword glued to the previous token still counts.
  auto atGluedKeyword = [&](std::size_t k) { return s[k] == '#' && k + 1 < n && isAsciiLetter(s[k + 1]); };

  while (i < n) {
    const char c = s[i];
    if (c == '\n') {
      ++i;
      ++line;
      lineStart = i;
      m_lineStarts.push_back(i);
      continue;
    }
    if (isSpace(c)) {
      ++i;
      continue;
    }
    if (atComment(i)) {
      while (i < n && s[i] != '\n') ++i;
      continue;
    }
    const std::size_t start = i;
    if (c == '!') {
      // A material name: "!name!" may hold spaces, but never crosses a line.
      std::size_t close = i + 1;
      while (close < n && s[close] != '!' && s[close] != '\n') ++close;
      if (close < n && s[close] == '!') {
        i = close + 1;
      } else {
        while (i < n && !isSpace(s[i])) ++i;
      }
    } else {
      ++i;
      while (i < n && !isSpace(s[i]) && !atComment(i) && !atGluedKeyword(i)) ++i;
    }
    RayToken tok;
    tok.text = std::string_view(s).substr(start, i - start);
    tok.line = line;
    tok.column = int(start - lineStart) + 1;
    tok.isKeyword = c == '#';
    m_tokens.push_back(tok);
  }
}

void RayLexer::groupCommands() {
  std::size_t k = 0;
  while (k < m_tokens.size() && !m_tokens[k].isKeyword) ++k;
  m_leading = k;
  while (k < m_tokens.size()) {
    RayCommand cmd;
    cmd.keyword = k;
    cmd.firstArg = k + 1;
    ++k;
    while (k < m_tokens.size() && !m_tokens[k].isKeyword) ++k;
    cmd.argCount = k - cmd.firstArg;
    m_commands.push_back(cmd);
  }
}

std::string RayLexer::lineText(int line) const {
  if (line < 1 || std::size_t(line) > m_lineStarts.size()) return {};
  const std::size_t start = m_lineStarts[std::size_t(line) - 1];
  std::size_t end = m_source.find('\n', start);
  if (end == std::string::npos) end = m_source.size();
  if (end > start && m_source[end - 1] == '\r') --end;
  std::string out = m_source.substr(start, std::min(end - start, kMaxShownLine));
  for (char& ch : out) {
    const auto u = static_cast<unsigned char>(ch);
    if (u < 0x20 && ch != '\t') ch = '?';
  }
  if (end - start > kMaxShownLine) out += " ...";
  return out;
}

}  // namespace raygrid
