// The one formatter for located scene errors: "file:line:col: error: message", the offending
// line, and the include chain. Loading throws SceneError; rendering never throws.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace raygrid {

struct SourceLocation {
  std::string file;
  int line = 0;    // 1-based; 0 = the file as a whole
  int column = 0;  // 1-based; 0 = unknown
};

class SceneError : public std::runtime_error {
 public:
  // message: what is wrong and what was expected. sourceLine: the text of the offending line
  // (may be empty). includeChain: "included from" locations, innermost first.
  SceneError(SourceLocation where, const std::string& message, const std::string& sourceLine = {},
             std::vector<SourceLocation> includeChain = {});
  const SourceLocation& where() const { return m_where; }

 private:
  SourceLocation m_where;
};

// "file:line:col: <severity>: message" (line and col omitted when 0).
std::string formatLocated(const SourceLocation& where, const std::string& severity, const std::string& message);

}  // namespace raygrid
