#include "raygrid/io/scene_error.h"

#include <fmt/format.h>

#include <algorithm>

namespace raygrid {

std::string formatLocated(const SourceLocation& where, const std::string& severity, const std::string& message) {
  std::string loc = where.file;
  if (where.line > 0) loc += fmt::format(":{}", where.line);
  if (where.line > 0 && where.column > 0) loc += fmt::format(":{}", where.column);
  return fmt::format("{}: {}: {}", loc, severity, message);
}

namespace {
std::string printable(std::string_view text) {
  std::string out(text);
  for (char& ch : out) {
    const auto u = static_cast<unsigned char>(ch);
    if ((u < 0x20 && ch != '\t') || u == 0x7f) ch = '?';
  }
  return out;
}
}  // namespace

std::string quotedLine(std::string_view line) {
  std::string out = printable(line.substr(0, kMaxQuotedLine));
  return line.size() > kMaxQuotedLine ? out + " ..." : out;
}

std::string quotedToken(std::string_view token) {
  if (token.size() <= kMaxQuotedToken) return printable(token);
  return fmt::format("{}... ({} bytes)", printable(token.substr(0, kMaxQuotedToken)), token.size());
}

namespace {
std::string buildMessage(const SourceLocation& where, const std::string& message, const std::string& sourceLine,
                         const std::vector<SourceLocation>& chain) {
  std::string out = formatLocated(where, "error", message);
  // fmt rather than operator+ sidesteps a GCC 12 -Wrestrict false positive.
  if (!sourceLine.empty()) {
    const std::string shown = quotedLine(sourceLine);
    out = fmt::format("{}\n  {}", out, shown);
    // No caret past what the quote shows (a column may be a gigabyte in).
    if (where.column > 0 && std::size_t(where.column) <= std::min(sourceLine.size(), kMaxQuotedLine) + 1)
      out = fmt::format("{}\n  {:>{}}", out, "^", where.column);
  }
  for (const auto& inc : chain) out = fmt::format("{}\n{}", out, formatLocated(inc, "note", "included from here"));
  return out;
}
}  // namespace

SceneError::SceneError(SourceLocation where, const std::string& message, const std::string& sourceLine,
                       std::vector<SourceLocation> includeChain)
    : std::runtime_error(buildMessage(where, message, sourceLine, includeChain)), m_where(std::move(where)) {}

}  // namespace raygrid
