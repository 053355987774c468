// Splits the text of a .ray file into located tokens, one command at a time: a `#keyword` token
// and the argument tokens up to the next keyword.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace raygrid {

struct RayToken {
  std::string_view text;      // a view into the source, which outlives the lexer
  std::int64_t line = 0;      // 1-based; 64-bit, as a file may hold more than 2^31 lines
  std::int64_t column = 0;    // 1-based, in bytes
  std::size_t lineStart = 0;  // offset of the token's line in the source, for quoting it
  bool isKeyword = false;     // starts with '#'
};

// A command is one keyword token and the tokens that follow it, as indices into tokens().
struct RayCommand {
  std::size_t keyword = 0;
  std::size_t firstArg = 0;
  std::size_t argCount = 0;  // all of them, stored or not (see RayLexer::kMaxStoredArgs)
};

// Reads commands on demand, so that memory follows the longest command, not the file: a file of
// 10^8 numbers or newlines costs its text and one command's tokens.
class RayLexer {
 public:
  // No command takes more arguments than this; tokens past it are counted, not kept.
  static constexpr std::size_t kMaxStoredArgs = 256;

  explicit RayLexer(std::string_view source);

  // Moves to the next command; false when there is none. tokens() then holds its keyword and
  // up to kMaxStoredArgs of its arguments, command() says where they are and how many there were.
  bool next();
  const std::vector<RayToken>& tokens() const { return m_tokens; }
  const RayCommand& command() const { return m_command; }
  // True when the current command is the file's last.
  bool atEnd() const { return !m_havePending; }

  // Tokens before the first keyword: never valid .ray, but they tell other formats apart. At
  // most kMaxStoredArgs are kept; leadingTokenCount() counts them all.
  const std::vector<RayToken>& leadingTokens() const { return m_leadingTokens; }
  std::size_t leadingTokenCount() const { return m_leading; }
  // True when the text holds NUL bytes near its start: a binary file, not a scene.
  bool looksBinary() const { return m_binary; }

  // The text of a token's line, trimmed of its line break; of a long line, one byte more than a
  // message quotes (SceneError cuts it and shows control bytes as '?').
  std::string lineText(const RayToken& at) const;

 private:
  bool scan(RayToken& token);
  // Scans tokens up to the next keyword (kept in m_pending) or the end, storing at most
  // kMaxStoredArgs of them in into and counting them all.
  void collectUntilKeyword(std::vector<RayToken>& into, std::size_t& count);

  std::string_view m_source;
  std::size_t m_pos = 0;
  std::int64_t m_line = 1;
  std::size_t m_lineStart = 0;
  RayToken m_pending;  // the keyword that ended the previous command
  bool m_havePending = false;
  std::vector<RayToken> m_tokens;
  RayCommand m_command;
  std::vector<RayToken> m_leadingTokens;
  std::size_t m_leading = 0;
  bool m_binary = false;
};

}  // namespace raygrid
