#include "raygrid/io/nff_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <memory>
#include <new>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "raygrid/io/byte_source.h"
#include "raygrid/io/file_access.h"
#include "raygrid/io/polygon_triangulation.h"
#include "raygrid/io/scene_error.h"

namespace raygrid {
namespace {

constexpr std::size_t kChunkBytes = std::size_t(1) << 20;
// No NFF word or number comes near this; a longer token is an error before it fills memory.
constexpr std::size_t kMaxTokenBytes = 4096;

// Whitespace-separated tokens with '#' comments to the end of the line. Line breaks carry no
// meaning (the original NFF puts a cone's numbers on two lines, the SPD on one). Input comes
// from memory or is read in chunks, so that memory follows the scene, not the file.
class NffLexer {
 public:
  struct Token {
    std::string_view text;  // valid until the next call to next() or peekChar()
    std::int64_t line = 0;  // 64-bit: a file may pass 2^31 lines
    std::int64_t column = 0;
  };

  NffLexer(ByteSource& source, std::string fileName) : m_source(&source), m_fileName(std::move(fileName)) {}
  NffLexer(std::string_view text, std::string fileName)
      : m_buf(text.begin(), text.end()),
        m_end(m_buf.size()),
        m_total(m_buf.size()),
        m_eof(true),
        m_fileName(std::move(fileName)) {
    skipByteOrderMark();
  }

  // Skips blanks and comments; the first byte of the next token, or -1 at the end of input.
  int peekChar() {
    if (!m_started) {
      m_started = true;
      if (m_end < 3) fill(nullptr);
      skipByteOrderMark();
    }
    for (;;) {
      if (m_pos == m_end && !fill(nullptr)) return -1;
      const char ch = m_buf[m_pos];
      if (ch == '\n') {
        ++m_pos;
        ++m_line;
        m_lineStart = m_pos;
        m_lineStartOffset = m_dropped + m_pos;
        m_lineHead.clear();
      } else if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\f' || ch == '\v') {
        ++m_pos;
      } else if (ch == '#') {
        for (;;) {
          if (m_pos == m_end && !fill(nullptr)) return -1;
          if (m_buf[m_pos] == '\n') break;
          ++m_pos;
        }
      } else {
        return static_cast<unsigned char>(ch);
      }
    }
  }

  // The next token; its text is empty at the end of input.
  Token next() {
    if (peekChar() < 0) return Token{{}, m_line, column(m_pos)};
    std::size_t start = m_pos;
    for (;;) {
      if (m_pos == m_end) {
        if (!fill(&start)) break;
        continue;
      }
      const char ch = m_buf[m_pos];
      if (ch == ' ' || ch == '\n' || ch == '\t' || ch == '\r' || ch == '\f' || ch == '\v') break;
      ++m_pos;
      if (m_pos - start > kMaxTokenBytes) {
        const Token at{std::string_view(m_buf.data() + start, m_pos - start), m_line, column(start)};
        error(at, fmt::format("a word of more than {} bytes ('{}'): not NFF", kMaxTokenBytes, quotedToken(at.text)));
      }
    }
    return Token{std::string_view(m_buf.data() + start, m_pos - start), m_line, column(start)};
  }

  [[noreturn]] void error(const Token& at, const std::string& message) const {
    throw SceneError(SourceLocation{m_fileName, at.line, at.column}, message,
                     at.line == m_line ? currentLineText() : std::string());
  }
  [[noreturn]] void errorAtEnd(const std::string& message) const {
    throw SceneError(SourceLocation{m_fileName, m_line, column(m_pos)}, message, currentLineText());
  }
  const std::string& fileName() const { return m_fileName; }
  std::int64_t line() const { return m_line; }
  bool atEnd() const { return m_eof && m_pos == m_end; }
  // Bytes of input consumed so far, and the whole input's size when known (0 if not).
  std::uint64_t bytesRead() const { return m_dropped + m_pos; }
  std::uint64_t totalBytes() const { return m_total; }
  void setTotalBytes(std::uint64_t total) { m_total = total; }

 private:
  // An editor's UTF-8 byte-order mark is no part of the first command.
  void skipByteOrderMark() {
    if (m_pos == 0 && m_end >= 3 && std::memcmp(m_buf.data(), "\xEF\xBB\xBF", 3) == 0)
      m_pos = m_lineStart = m_lineStartOffset = 3;
  }

  std::int64_t column(std::size_t at) const { return std::int64_t(m_dropped + at - m_lineStartOffset) + 1; }

  std::string currentLineText() const {
    if (!m_lineHead.empty()) return m_lineHead;
    std::size_t end = m_lineStart;
    while (end < m_end && end - m_lineStart <= kMaxQuotedLine && m_buf[end] != '\n' && m_buf[end] != '\r') ++end;
    return std::string(m_buf.data() + m_lineStart, end - m_lineStart);
  }

  // Reads more input, keeping the token being scanned and the current line's start (error
  // messages quote it); of a line longer than a quote, only the quote is kept, so that a file
  // of one endless line does not fill memory. False at the end of input.
  bool fill(std::size_t* tokenStart) {
    if (m_eof) return false;
    if (m_lineHead.empty() && m_pos - m_lineStart > kMaxQuotedLine) {
      m_lineHead.assign(m_buf.data() + m_lineStart, kMaxQuotedLine + 1);
    }
    std::size_t keep = m_lineHead.empty() ? std::min(m_lineStart, m_pos) : m_pos;
    if (tokenStart) keep = std::min(keep, *tokenStart);
    if (keep > 0) {
      std::memmove(m_buf.data(), m_buf.data() + keep, m_end - keep);
      m_end -= keep;
      m_dropped += keep;
      m_pos -= keep;
      m_lineStart = m_lineStart >= keep ? m_lineStart - keep : 0;
      if (tokenStart) *tokenStart -= keep;
    }
    if (m_buf.size() - m_end < kChunkBytes) m_buf.resize(m_end + kChunkBytes);
    const std::size_t got = m_source->read(m_buf.data() + m_end, m_buf.size() - m_end);
    if (got == 0) {
      m_eof = true;
      return false;
    }
    m_end += got;
    return true;
  }

  ByteSource* m_source = nullptr;
  std::vector<char> m_buf;
  std::size_t m_pos = 0, m_end = 0, m_lineStart = 0;
  std::uint64_t m_dropped = 0, m_total = 0;
  bool m_eof = false, m_started = false;
  std::int64_t m_line = 1;
  std::uint64_t m_lineStartOffset = 0;  // of the current line, from the start of the input
  std::string m_lineHead;               // the start of a long current line whose bytes were dropped
  std::string m_fileName;
};

using Token = NffLexer::Token;

// Builds the scene command by command; see docs/formats.md for the mapping onto raygrid.
class NffParser {
 public:
  NffParser(NffLexer& lexer, const NffReadOptions& options) : m_lex(lexer), m_exactCones(options.coneSegments == 0) {
    m_scene.sourcePath = lexer.fileName();
    const int segments = std::max(3, options.coneSegments);
    for (int i = 0; i < segments; ++i) {
      const double theta = 2 * std::numbers::pi * i / segments;
      m_ring.push_back({std::cos(theta), std::sin(theta)});
      const double mid = theta + std::numbers::pi / segments;
      m_midRing.push_back({std::cos(mid), std::sin(mid)});
    }
  }

  SceneDesc run() {
    for (;;) {
      const Token command = m_lex.next();
      const std::string_view c = command.text;
      if (c.empty()) break;
      if (c == "p")
        readPolygon(false);
      else if (c == "pp")
        readPolygon(true);
      else if (c == "s")
        readSphere();
      else if (c == "c")
        readCone(command);
      else if (c == "f")
        readMaterial(command);
      else if (c == "l")
        readLight();
      else if (c == "b")
        m_scene.background = vec3("background colour");
      else if (c == "v")
        readView();
      else
        m_lex.error(command,
                    fmt::format("unknown NFF command '{}' (expected b, v, l, f, s, c, p or pp)", quotedToken(c)));
    }
    // The SPD writes lights without colour and means them to share a unit budget.
    const double share = 1.0 / std::sqrt(double(std::max<std::size_t>(1, m_scene.lights.size())));
    for (const std::size_t i : m_uncolouredLights)
      m_scene.lights[i].diffuse = m_scene.lights[i].specular = Color(share);
    if (m_degenerate > 0)
      m_scene.warnings.push_back(
          formatLocated(SourceLocation{m_lex.fileName(), 0, 0}, "warning",
                        fmt::format("skipped {} degenerate polygon(s) or cone(s) with no area", m_degenerate)));
    return std::move(m_scene);
  }

 private:
  // Growing a vector of a million 200-byte triangles costs more than parsing them (copies and
  // page faults), so the first primitive of each kind reserves for the rest of the input at
  // the densest spelling the SPD uses; an overestimate only reserves untouched address space.
  template <typename T>
  void reserveOnce(bool& done, SceneVector<T>& items, double itemsPerByte) {
    if (done) return;
    done = true;
    const std::uint64_t total = m_lex.totalBytes(), read = m_lex.bytesRead();
    if (total <= read) return;
    try {
      items.reserve(items.size() + std::size_t(double(total - read) * itemsPerByte));
    } catch (const std::exception&) {
      // Only a hint (xz's index may lie): the vector grows as usual.
    }
  }

  double number(const char* what) { return parseToken(m_lex.next(), what); }

  int integer(const char* what, int minimum) {
    const Token t = m_lex.next();
    if (t.text.empty()) m_lex.errorAtEnd(fmt::format("unexpected end of file: expected {}", what));
    int value = 0;
    const auto [ptr, ec] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), value);
    if (ec != std::errc() || ptr != t.text.data() + t.text.size())
      m_lex.error(t, fmt::format("expected {} (a whole number), found '{}'", what, quotedToken(t.text)));
    if (value < minimum) m_lex.error(t, fmt::format("{} must be at least {}, found {}", what, minimum, value));
    return value;
  }

  Vec3 vec3(const char* what) {
    const double x = number(what);
    const double y = number(what);
    return Vec3(x, y, number(what));
  }

  Token keyword(std::string_view expected) {
    const Token t = m_lex.next();
    if (t.text.empty())
      m_lex.errorAtEnd(fmt::format("unexpected end of file: expected '{}' in the view block", expected));
    if (t.text != expected)
      m_lex.error(t,
                  fmt::format("expected '{}' in the view block (from, at, up, angle, hither, resolution), found '{}'",
                              expected, quotedToken(t.text)));
    return t;
  }

  void readView() {
    keyword("from");
    const Vec3 from = vec3("a 'from' coordinate");
    const Token atToken = keyword("at");
    const Vec3 at = vec3("an 'at' coordinate");
    const Token upToken = keyword("up");
    const Vec3 up = vec3("an 'up' coordinate");
    keyword("angle");
    const Token angleToken = m_lex.next();
    const double angle = parseToken(angleToken, "the field of view in degrees");
    if (!(angle > 0 && angle < 180))
      m_lex.error(angleToken, fmt::format("angle must lie in (0, 180) degrees, found {}", angle));
    keyword("hither");
    number("the hither distance");  // raygrid starts rays at the eye; the SPD's hither is tiny anyway
    keyword("resolution");
    m_scene.imageWidth = integer("the image width", 1);
    m_scene.imageHeight = integer("the image height", 1);

    if (lengthSquared(at - from) == 0) m_lex.error(atToken, "'at' equals 'from': the view has no direction");
    if (lengthSquared(cross(at - from, up)) == 0)
      m_lex.error(upToken, "'up' is zero or parallel to the view direction");
    m_scene.hasCamera = true;
    m_scene.camera.eye = from;
    m_scene.camera.dir = normalize(at - from);
    m_scene.camera.up = up;
    m_scene.camera.halfAngle = angle / 2 * std::numbers::pi / 180;
    m_scene.camera.angleSpansPixelCentres = true;
  }

  double parseToken(const Token& t, const char* what) {
    if (t.text.empty()) m_lex.errorAtEnd(fmt::format("unexpected end of file: expected {}", what));
    const char* first = t.text.data();
    const char* last = first + t.text.size();
    if (*first == '+') ++first;
    double value = 0;
    const auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || ptr != last || !std::isfinite(value))
      m_lex.error(t, fmt::format("expected {} (a number), found '{}'", what, quotedToken(t.text)));
    return value;
  }

  void readLight() {
    LightDesc light;
    light.kind = LightKind::Point;
    light.position = vec3("a light position coordinate");
    // The colour is optional; a command never starts like a number, so one byte decides.
    const int ch = m_lex.peekChar();
    if (ch >= 0 && (std::isdigit(ch) || ch == '-' || ch == '+' || ch == '.')) {
      light.diffuse = light.specular = vec3("a light colour component");
    } else {
      m_uncolouredLights.push_back(m_scene.lights.size());
    }
    m_scene.lights.push_back(light);
  }

  void readMaterial(const Token& command) {
    MaterialDesc m;
    m.name = fmt::format("f@{}", command.line);
    const Color rgb = vec3("a material colour component");
    const double kd = number("the diffuse weight Kd");
    const double ks = number("the specular weight Ks");
    const double shine = number("the Phong exponent Shine");
    const double t = number("the transmittance T");
    const double ior = number("the index of refraction");
    m.ambient = Color(0);  // NFF has no ambient term (docs/formats.md)
    m.diffuse = kd * rgb;
    m.specular = Color(ks);
    m.shininess = shine;
    m.transmission = Color(t);
    m.ior = ior;
    m_material = static_cast<int>(m_scene.materials.size());
    m_scene.materials.push_back(std::move(m));
  }

  void readSphere() {
    reserveOnce(m_reservedSpheres, m_scene.spheres, 1.0 / 40);  // "s x y z r" lines
    SphereDesc s;
    s.center = vec3("a sphere centre coordinate");
    const Token r = m_lex.next();
    s.radius = parseToken(r, "the sphere radius");
    if (!(s.radius > 0)) m_lex.error(r, fmt::format("sphere radius must be positive, found {}", s.radius));
    s.material = m_material;
    m_scene.spheres.push_back(s);
  }

  void readPolygon(bool withNormals) {
    reserveOnce(m_reservedPolygons, m_scene.triangles, 1.0 / 80);  // "p 3" and three vertex lines
    const int n = integer(withNormals ? "the vertex count of a 'pp' polygon" : "the vertex count of a 'p' polygon", 3);
    // Grown as vertices arrive, so that a corrupt count fails on the missing vertices instead
    // of allocating for them.
    m_points.clear();
    m_normals.clear();
    for (int i = 0; i < n; ++i) {
      // A polygon cut short usually runs into the next command; say so rather than complain
      // about a number.
      const int ch = m_lex.peekChar();
      if (ch < 0) m_lex.errorAtEnd(fmt::format("unexpected end of file: the polygon has {} of its {} vertices", i, n));
      if (std::isalpha(ch))
        m_lex.error(m_lex.next(), fmt::format("polygon cut short: expected {} vertices, found {}", n, i));
      m_points.push_back(vec3("a polygon vertex coordinate"));
      m_normals.push_back(withNormals ? normalize(vec3("a vertex normal component")) : Vec3());
    }
    auto add = [&](int a, int b, int c) {
      TriangleDesc t;
      const int ids[3] = {a, b, c};
      for (int k = 0; k < 3; ++k) t.v[k] = VertexDesc{m_points[ids[k]], m_normals[ids[k]], Vec2{}};
      t.material = m_material;
      m_scene.triangles.push_back(t);
    };
    if (n == 3) {
      add(0, 1, 2);
      return;
    }
    const auto triangles = triangulatePolygon(m_points);
    if (triangles.empty()) ++m_degenerate;
    for (const auto& t : triangles) add(t[0], t[1], t[2]);
  }

  void readCone(const Token& command) {
    const Vec3 base = vec3("a cone base coordinate");
    const double r0 = number("the cone base radius");
    const Vec3 apex = vec3("a cone apex coordinate");
    const double r1 = number("the cone apex radius");
    if (r0 < 0 || r1 < 0) m_lex.error(command, "cone radii must not be negative");
    const Vec3 axis = apex - base;
    const double h = length(axis);
    if (h == 0 || (r0 == 0 && r1 == 0)) {
      ++m_degenerate;
      return;
    }
    if (m_exactCones) {
      m_scene.cones.push_back(ConeDesc{base, r0, apex, r1, m_material});
      return;
    }
    // Right-handed frame (u, v, w) with w along the axis, so that the facets wind outward.
    const Vec3 w = axis / h;
    const Vec3 helper = std::abs(w.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    const Vec3 u = normalize(cross(w, helper));
    const Vec3 v = cross(w, u);
    // The surface normal of a cone side tilts back along the axis by the radius change.
    auto normalAt = [&](const std::array<double, 2>& cs) {
      return normalize(h * (cs[0] * u + cs[1] * v) - (r1 - r0) * w);
    };
    const int segments = static_cast<int>(m_ring.size());
    reserveOnce(m_reservedCones, m_scene.triangles, 2.0 * segments / 50);  // one line per cone
    for (int i = 0; i < segments; ++i) {
      const auto& c0 = m_ring[i];
      const auto& c1 = m_ring[(i + 1) % segments];
      const Vec3 d0 = c0[0] * u + c0[1] * v, d1 = c1[0] * u + c1[1] * v;
      const VertexDesc b0{base + r0 * d0, normalAt(c0), {}}, b1{base + r0 * d1, normalAt(c1), {}};
      const VertexDesc a0{apex + r1 * d0, normalAt(c0), {}}, a1{apex + r1 * d1, normalAt(c1), {}};
      // A tip (radius 0) is one point; give it the normal halfway round the facet.
      const Vec3 tipNormal = normalAt(m_midRing[i]);
      TriangleDesc t;
      t.material = m_material;
      if (r1 > 0 && r0 > 0) {
        t.v[0] = b0, t.v[1] = b1, t.v[2] = a1;
        m_scene.triangles.push_back(t);
        t.v[0] = b0, t.v[1] = a1, t.v[2] = a0;
        m_scene.triangles.push_back(t);
      } else if (r1 == 0) {
        t.v[0] = b0, t.v[1] = b1, t.v[2] = VertexDesc{apex, tipNormal, {}};
        m_scene.triangles.push_back(t);
      } else {
        t.v[0] = VertexDesc{base, tipNormal, {}}, t.v[1] = a1, t.v[2] = a0;
        m_scene.triangles.push_back(t);
      }
    }
  }

  NffLexer& m_lex;
  SceneDesc m_scene;
  int m_material = -1;
  bool m_reservedSpheres = false, m_reservedPolygons = false, m_reservedCones = false;
  std::size_t m_degenerate = 0;
  std::vector<std::size_t> m_uncolouredLights;
  std::vector<Vec3> m_points, m_normals;
  std::vector<std::array<double, 2>> m_ring, m_midRing;  // (cos, sin) at facet edges and middles
  bool m_exactCones = false;                             // coneSegments 0: ConeDescs, no facets
};

}  // namespace

SceneDesc readNffText(std::string_view text, const std::string& fileName, const NffReadOptions& options) {
  NffLexer lexer(text, fileName);
  return NffParser(lexer, options).run();
}

SceneDesc readNffFile(const std::string& path, const NffReadOptions& options) {
  RegularFile file(path, "scene");
  const std::unique_ptr<ByteSource> source = openByteSource(file, path);
  NffLexer lexer(*source, path);
  lexer.setTotalBytes(isXzName(path) ? xzUncompressedSize(file) : file.size());
  try {
    return NffParser(lexer, options).run();
  } catch (const std::bad_alloc&) {
    throw SceneError(SourceLocation{path, lexer.line(), 0},
                     "out of memory (the scene holds more than this machine can)");
  }
}

}  // namespace raygrid
