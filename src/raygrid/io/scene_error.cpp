#include "raygrid/io/scene_error.h"

#include <fmt/format.h>

namespace raygrid {

std::string formatLocated(const SourceLocation& where, const std::string& severity, const std::string& message) {
  std::string loc = where.file;
  if (where.line > 0) loc += fmt::format(":{}", where.line);
  if (where.line > 0 && where.column > 0) loc += fmt::format(":{}", where.column);
  return fmt::format("{}: {}: {}", loc, severity, message);
}

namespace {
std::string buildMessage(const SourceLocation& where, const std::string& message, const std::string& sourceLine,
                         const std::vector<SourceLocation>& chain) {
  std::string out = formatLocated(where, "error", message);
  // fmt rather than operator+ sidesteps a GCC 12 -Wrestrict false positive.
  if (!sourceLine.empty()) {
    out = fmt::format("{}\n  {}", out, sourceLine);
    if (where.column > 0) out = fmt::format("{}\n  {:>{}}", out, "^", where.column);
  }
  for (const auto& inc : chain) out = fmt::format("{}\n{}", out, formatLocated(inc, "note", "included from here"));
  return out;
}
}  // namespace

SceneError::SceneError(SourceLocation where, const std::string& message, const std::string& sourceLine,
                       std::vector<SourceLocation> includeChain)
    : std::runtime_error(buildMessage(where, message, sourceLine, includeChain)), m_where(std::move(where)) {}

}  // namespace raygrid
