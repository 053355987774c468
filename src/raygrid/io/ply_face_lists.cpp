#include "raygrid/io/ply_face_lists.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string_view>

#include "raygrid/io/scene_error.h"

namespace raygrid {
namespace {

enum class PlyFormat { Ascii, LittleEndian, BigEndian };

struct PlyProperty {
  std::string name;
  int size = 0;           // bytes of a scalar, or of a list's items
  bool isFloat = false;   // of a scalar or of a list's items
  bool isSigned = false;  // of a scalar or of a list's items
  int countSize = 0;      // > 0: a list whose length is stored in this many bytes
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
  int line = 0;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  std::size_t bodyOffset = 0;  // first byte after end_header's line
  int bodyLine = 0;            // the 1-based line the body starts on (ASCII)
};

// Scalar type names of the PLY specification, old and new spellings.
bool scalarType(const std::string& name, int& size, bool& isFloat, bool& isSigned) {
  struct Type {
    const char* a;
    const char* b;
    int size;
    bool isFloat, isSigned;
  };
  static const Type kTypes[] = {{"char", "int8", 1, false, true},    {"uchar", "uint8", 1, false, false},
                                {"short", "int16", 2, false, true},  {"ushort", "uint16", 2, false, false},
                                {"int", "int32", 4, false, true},    {"uint", "uint32", 4, false, false},
                                {"float", "float32", 4, true, true}, {"double", "float64", 8, true, true}};
  for (const Type& t : kTypes)
    if (name == t.a || name == t.b) {
      size = t.size, isFloat = t.isFloat, isSigned = t.isSigned;
      return true;
    }
  return false;
}

[[noreturn]] void fail(const std::string& path, int line, const std::string& message, const std::string& text = {}) {
  throw SceneError(SourceLocation{path, line, 0}, message, text);
}

std::string readWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, 0, "cannot open the file");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

PlyHeader parseHeader(const std::string& path, const std::string& data) {
  PlyHeader h;
  std::size_t pos = 0;
  int line = 0;
  bool sawFormat = false;
  while (true) {
    if (pos >= data.size()) fail(path, line, "the header has no end_header line (the file ends here)");
    std::size_t end = data.find('\n', pos);
    if (end == std::string::npos) end = data.size();
    std::string text = data.substr(pos, end - pos);
    if (!text.empty() && text.back() == '\r') text.pop_back();
    pos = end + 1;
    ++line;
    std::istringstream words(text);
    std::string word;
    words >> word;
    if (line == 1) {
      if (word != "ply") fail(path, 1, "not a PLY file: expected 'ply' on the first line", text);
      continue;
    }
    if (word.empty() || word == "comment" || word == "obj_info") continue;
    if (word == "end_header") break;
    if (word == "format") {
      std::string f;
      words >> f;
      if (f == "ascii")
        h.format = PlyFormat::Ascii;
      else if (f == "binary_little_endian")
        h.format = PlyFormat::LittleEndian;
      else if (f == "binary_big_endian")
        h.format = PlyFormat::BigEndian;
      else
        fail(path, line, "unknown format '" + f + "' (expected ascii, binary_little_endian or binary_big_endian)",
             text);
      sawFormat = true;
    } else if (word == "element") {
      PlyElement e;
      long long count = -1;
      words >> e.name >> count;
      if (e.name.empty() || count < 0) fail(path, line, "expected 'element NAME COUNT'", text);
      e.count = std::size_t(count);
      e.line = line;
      h.elements.push_back(std::move(e));
    } else if (word == "property") {
      if (h.elements.empty()) fail(path, line, "a property before any element", text);
      PlyProperty p;
      std::string type;
      words >> type;
      if (type == "list") {
        std::string countType, itemType;
        words >> countType >> itemType >> p.name;
        int countSize = 0;
        bool f = false, s = false;
        if (!scalarType(countType, countSize, f, s) || f || !scalarType(itemType, p.size, p.isFloat, p.isSigned))
          fail(path, line, "expected 'property list COUNT-TYPE ITEM-TYPE NAME' with integer count type", text);
        p.countSize = countSize;
      } else {
        words >> p.name;
        if (!scalarType(type, p.size, p.isFloat, p.isSigned))
          fail(path, line, "unknown property type '" + type + "'", text);
      }
      h.elements.back().properties.push_back(std::move(p));
    } else {
      fail(path, line, "unknown header line '" + word + "'", text);
    }
  }
  if (!sawFormat) fail(path, 0, "the header has no format line");
  h.bodyOffset = pos;
  h.bodyLine = line + 1;
  return h;
}

// Reads a binary body value by value; every read is bounds-checked.
class BinaryBody {
 public:
  BinaryBody(const std::string& path, const std::string& data, std::size_t offset, bool bigEndian)
      : m_path(path), m_data(data), m_pos(offset), m_swap(bigEndian != (std::endian::native == std::endian::big)) {}

  double value(int size, bool isFloat, bool isSigned) {
    if (m_pos + std::size_t(size) > m_data.size()) fail(m_path, 0, "the file ends inside its data (truncated)");
    unsigned char b[8];
    std::memcpy(b, m_data.data() + m_pos, std::size_t(size));
    m_pos += std::size_t(size);
    if (m_swap)
      for (int i = 0; i < size / 2; ++i) std::swap(b[i], b[size - 1 - i]);
    if (isFloat && size == 4) {
      float f = 0;
      std::memcpy(&f, b, 4);
      return double(f);
    }
    std::uint64_t u = 0;
    std::memcpy(&u, b, std::size_t(std::clamp(size, 1, 8)));  // little-endian host: the low bytes
    if (isFloat) return std::bit_cast<double>(u);
    if (isSigned && size < 8 && (b[size - 1] & 0x80)) u |= ~std::uint64_t(0) << (8 * size);
    return isSigned ? double(std::int64_t(u)) : double(u);
  }
  void skip(std::size_t bytes) {
    if (m_pos + bytes > m_data.size()) fail(m_path, 0, "the file ends inside its data (truncated)");
    m_pos += bytes;
  }

 private:
  const std::string& m_path;
  const std::string& m_data;
  std::size_t m_pos;
  bool m_swap;
};

// Collects triangles from index lists, fanned (faces) or stripped, checking every index.
class TriangleSink {
 public:
  TriangleSink(const std::string& path, std::size_t vertices) : m_path(path), m_vertices(vertices) {}

  void add(const std::vector<long long>& list, bool strip, int line, std::string_view text) {
    for (long long i : list)
      if (i != -1 || !strip) {
        if (i < 0 || std::size_t(i) >= m_vertices)
          fail(m_path, line,
               fmt::format("vertex index {} out of range (the file has {} vertices; expected 0 to {}{})", i, m_vertices,
                           m_vertices == 0 ? 0 : m_vertices - 1, strip ? ", or -1 to restart a strip" : ""),
               std::string(text));
      }
    if (!strip) {
      for (std::size_t k = 2; k < list.size(); ++k) push(list[0], list[k - 1], list[k]);
      return;
    }
    std::size_t start = 0;
    for (std::size_t k = 0; k < list.size(); ++k) {
      if (list[k] == -1) {
        start = k + 1;
        continue;
      }
      if (k < start + 2) continue;
      if ((k - start) % 2 == 0)
        push(list[k - 2], list[k - 1], list[k]);
      else
        push(list[k - 1], list[k - 2], list[k]);
    }
  }
  std::vector<std::array<std::uint32_t, 3>>& triangles() { return m_triangles; }

 private:
  void push(long long a, long long b, long long c) {
    if (a == b || b == c || a == c) return;  // the strip's joins
    m_triangles.push_back({std::uint32_t(a), std::uint32_t(b), std::uint32_t(c)});
  }

  const std::string& m_path;
  std::size_t m_vertices;
  std::vector<std::array<std::uint32_t, 3>> m_triangles;
};

std::size_t vertexCount(const PlyHeader& h) {
  for (const PlyElement& e : h.elements)
    if (e.name == "vertex") return e.count;
  return 0;
}

bool holdsIndices(const PlyElement& e) { return e.name == "face" || e.name == "tristrips"; }

void readAscii(const std::string& path, const std::string& data, const PlyHeader& h, TriangleSink& sink) {
  std::vector<long long> spare;  // a second list property of an element, read and ignored
  std::size_t pos = h.bodyOffset;
  int line = h.bodyLine - 1;
  std::vector<long long> list;
  for (const PlyElement& e : h.elements) {
    for (std::size_t n = 0; n < e.count; ++n) {
      std::string_view text;
      do {  // blank lines carry nothing
        if (pos >= data.size())
          fail(path, line, fmt::format("the file ends after {} of {} '{}' elements (truncated)", n, e.count, e.name));
        std::size_t end = data.find('\n', pos);
        if (end == std::string::npos) end = data.size();
        text = std::string_view(data).substr(pos, end - pos);
        pos = end + 1;
        ++line;
      } while (text.find_first_not_of(" \t\r") == std::string_view::npos);
      std::size_t at = 0;
      std::string_view token;
      // The next number on the line; from_chars rather than a stream: this runs a million times.
      auto number = [&](const std::string& what) {
        at = std::min(text.size(), text.find_first_not_of(" \t\r", at));
        const std::size_t end = std::min(text.size(), text.find_first_of(" \t\r", at));
        token = text.substr(at, end - at);
        at = end;
        if (token.empty())
          fail(path, line, fmt::format("expected {} of '{}', the line ends here", what, e.name), std::string(text));
        double v = 0;
        const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
        if (ec != std::errc() || ptr != token.data() + token.size())
          fail(path, line, fmt::format("expected {} (a number), found '{}'", what, token), std::string(text));
        return v;
      };
      bool listRead = false;
      for (const PlyProperty& p : e.properties) {
        if (p.countSize == 0) {
          number(p.name);
          continue;
        }
        const double count = number("a list length");
        if (count < 0 || count != double(static_cast<long long>(count)))
          fail(path, line, fmt::format("expected a list length (a whole number), found '{}'", token),
               std::string(text));
        std::vector<long long>& values = listRead ? spare : list;
        values.clear();
        for (long long k = 0; k < static_cast<long long>(count); ++k)
          values.push_back(static_cast<long long>(number("a vertex index")));
        listRead = true;
      }
      if (listRead && holdsIndices(e)) sink.add(list, e.name == "tristrips", line, text);
    }
  }
}

void readBinary(const std::string& path, const std::string& data, const PlyHeader& h, TriangleSink& sink) {
  BinaryBody body(path, data, h.bodyOffset, h.format == PlyFormat::BigEndian);
  std::vector<long long> list;
  for (const PlyElement& e : h.elements) {
    std::size_t fixed = 0;
    bool hasList = false;
    for (const PlyProperty& p : e.properties) {
      fixed += std::size_t(p.size);
      hasList = hasList || p.countSize > 0;
    }
    if (!holdsIndices(e) && !hasList) {
      if (fixed > 0 && e.count > (data.size() / fixed) + 1)
        fail(path, 0, fmt::format("the file is too short for its {} '{}' elements (truncated)", e.count, e.name));
      body.skip(fixed * e.count);
      continue;
    }
    for (std::size_t n = 0; n < e.count; ++n) {
      bool listRead = false;
      for (const PlyProperty& p : e.properties) {
        if (p.countSize == 0) {
          body.value(p.size, p.isFloat, p.isSigned);
          continue;
        }
        const auto count = static_cast<long long>(body.value(p.countSize, false, false));
        std::vector<long long> values;
        values.reserve(std::size_t(std::min<long long>(count, 1 << 20)));
        for (long long k = 0; k < count; ++k)
          values.push_back(static_cast<long long>(body.value(p.size, p.isFloat, p.isSigned)));
        if (!listRead) list = std::move(values), listRead = true;
      }
      if (listRead && holdsIndices(e)) sink.add(list, e.name == "tristrips", 0, {});
    }
  }
}

}  // namespace

PlyLayout readPlyLayout(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, 0, "cannot open the file");
  // The header alone: read up to its end, which is near the start.
  std::string head;
  for (std::string text; std::getline(in, text);) {
    head += text + '\n';
    if (text.rfind("end_header", 0) == 0) break;
  }
  const PlyHeader h = parseHeader(path, head);
  PlyLayout layout;
  layout.vertexCount = vertexCount(h);
  for (const PlyElement& e : h.elements) layout.hasStrips = layout.hasStrips || e.name == "tristrips";
  return layout;
}

std::vector<std::array<std::uint32_t, 3>> readPlyTriangles(const std::string& path) {
  const std::string data = readWhole(path);
  const PlyHeader h = parseHeader(path, data);
  TriangleSink sink(path, vertexCount(h));
  if (h.format == PlyFormat::Ascii)
    readAscii(path, data, h, sink);
  else
    readBinary(path, data, h, sink);
  return std::move(sink.triangles());
}

}  // namespace raygrid
