#include "raygrid/io/ray_lexer.h"

#include <algorithm>

#include "raygrid/io/scene_error.h"

namespace raygrid {
namespace {

constexpr std::size_t kBinaryProbeBytes = 4096;

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }
bool isAsciiLetter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }

}  // namespace

RayLexer::RayLexer(std::string_view source) : m_source(source) {
  const std::size_t probe = std::min(m_source.size(), kBinaryProbeBytes);
  m_binary = m_source.substr(0, probe).find('\0') != std::string_view::npos;
  // A UTF-8 byte-order mark is an editor's artefact, not a token.
  if (m_source.substr(0, 3) == "\xEF\xBB\xBF") m_pos = 3;
  collectUntilKeyword(m_leadingTokens, m_leading);
}

void RayLexer::collectUntilKeyword(std::vector<RayToken>& into, std::size_t& count) {
  RayToken token;
  while (scan(token)) {
    if (token.isKeyword) {
      m_pending = token;
      m_havePending = true;
      return;
    }
    if (count < kMaxStoredArgs) into.push_back(token);
    ++count;
  }
}

bool RayLexer::next() {
  if (!m_havePending) return false;
  m_tokens.clear();
  m_tokens.push_back(m_pending);
  m_havePending = false;
  m_command = RayCommand{0, 1, 0};
  collectUntilKeyword(m_tokens, m_command.argCount);
  return true;
}

bool RayLexer::scan(RayToken& token) {
  const std::string_view s = m_source;
  const std::size_t n = s.size();
  std::size_t i = m_pos;
  auto atComment = [&](std::size_t k) { return k + 1 < n && s[k] == '/' && s[k + 1] == '/'; };
  // Concatenated files ("#group_end#material_num", a file that lacked its final newline) are
  // split at a '#' that begins a word, so a keyword glued to the previous token still counts.
  auto atGluedKeyword = [&](std::size_t k) { return s[k] == '#' && k + 1 < n && isAsciiLetter(s[k + 1]); };

  for (;;) {
    if (i >= n) {
      m_pos = i;
      return false;
    }
    const char c = s[i];
    if (c == '\n') {
      ++i;
      ++m_line;
      m_lineStart = i;
    } else if (isSpace(c)) {
      ++i;
    } else if (atComment(i)) {
      while (i < n && s[i] != '\n') ++i;
    } else {
      break;
    }
  }
  const char c = s[i];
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
  m_pos = i;
  token.text = s.substr(start, i - start);
  token.line = m_line;
  token.column = std::int64_t(start - m_lineStart) + 1;
  token.lineStart = m_lineStart;
  token.isKeyword = c == '#';
  return true;
}

std::string RayLexer::lineText(const RayToken& at) const {
  if (at.line < 1 || at.lineStart > m_source.size()) return {};
  // Only as far as a quote shows: a line of a gigabyte is not searched to its end.
  const std::string_view rest = m_source.substr(at.lineStart, kMaxQuotedLine + 2);
  std::size_t end = std::min(rest.find('\n'), rest.size());
  if (end <= kMaxQuotedLine && end > 0 && rest[end - 1] == '\r') --end;
  return std::string(rest.substr(0, std::min(end, kMaxQuotedLine + 1)));
}

}  // namespace raygrid
