// The one formatter for located scene errors: "file:line:col: error: message", the offending
// line, and the include chain. Loading throws SceneError; rendering never throws.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace raygrid {

struct SourceLocation {
  std::string file;
  std::int64_t line = 0;    // 1-based; 0 = the file as a whole (64-bit: files pass 2^31 lines)
  std::int64_t column = 0;  // 1-based; 0 = unknown
};

class SceneError : public std::runtime_error {
 public:
  // message: what is wrong and what was expected. sourceLine: the text of the offending line
  // (may be empty; quoted by quotedLine, so kMaxQuotedLine + 1 bytes of it are enough). includeChain: "included from"
  // locations, innermost first.
  SceneError(SourceLocation where, const std::string& message, const std::string& sourceLine = {},
             std::vector<SourceLocation> includeChain = {});
  const SourceLocation& where() const { return m_where; }

 private:
  SourceLocation m_where;
};

// The most of a line, and of a token, that a message quotes: a line's worth, so that a gigabyte
// token or line makes a short message.
constexpr std::size_t kMaxQuotedLine = 200;
constexpr std::size_t kMaxQuotedToken = 64;

// A source line as messages show it: control bytes as '?', cut to kMaxQuotedLine bytes and " ..."
// (SceneError quotes the line it is given so).
std::string quotedLine(std::string_view line);
// A token as messages quote it: at most kMaxQuotedToken bytes, control bytes as '?', and when cut
// "... (N bytes)" after it.
std::string quotedToken(std::string_view token);

// "file:line:col: <severity>: message" (line and col omitted when 0).
std::string formatLocated(const SourceLocation& where, const std::string& severity, const std::string& message);

}  // namespace raygrid
