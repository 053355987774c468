// Splits the text of a .ray file into located tokens and groups them into commands: a
// `#keyword` token and the argument tokens up to the next keyword.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace raygrid {

struct RayToken {
  std::string_view text;   // a view into the lexer's own copy of the source
  int line = 0;            // 1-based
  int column = 0;          // 1-based, in bytes
  bool isKeyword = false;  // starts with '#'
};

// A command is one keyword token and the tokens that follow it, as indices into tokens().
struct RayCommand {
  std::size_t keyword = 0;
  std::size_t firstArg = 0;
  std::size_t argCount = 0;
};

// Owns the source text; tokens view into it, so a lexer is neither copied nor moved.
class RayLexer {
 public:
  explicit RayLexer(std::string source);
  RayLexer(const RayLexer&) = delete;
  RayLexer& operator=(const RayLexer&) = delete;

  const std::vector<RayToken>& tokens() const { return m_tokens; }
  const std::vector<RayCommand>& commands() const { return m_commands; }
  // Tokens before the first keyword: never valid .ray, but they tell other formats apart.
  std::size_t leadingTokenCount() const { return m_leading; }
  // True when the text holds NUL bytes near its start: a binary file, not a scene.
  bool looksBinary() const { return m_binary; }

  // The text of a 1-based line, trimmed of its line break, with control bytes shown as '?' and
  // long lines cut, so that an error message stays printable whatever the file held.
  std::string lineText(int line) const;

 private:
  void tokenize();
  void groupCommands();

  std::string m_source;
  std::vector<std::size_t> m_lineStarts;
  std::vector<RayToken> m_tokens;
  std::vector<RayCommand> m_commands;
  std::size_t m_leading = 0;
  bool m_binary = false;
};

}  // namespace raygrid
