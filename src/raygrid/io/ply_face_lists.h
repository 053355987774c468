// The face and triangle-strip index lists of a PLY file, read by raygrid itself: assimp 5.2 turns
// a `tristrips` element into a single wrong triangle, so files that have one are indexed here.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace raygrid {

// What the header says about the file's vertices and whether it holds triangle strips.
struct PlyLayout {
  std::size_t vertexCount = 0;
  bool hasStrips = false;  // a `tristrips` element
};

// Reads just the header. Throws SceneError naming the file (and, for ASCII, the line).
PlyLayout readPlyLayout(const std::string& path);

// The triangles of every `face` (fanned) and `tristrips` element (a strip restarts at index -1;
// odd triangles are flipped so that the strip keeps one winding; triangles that repeat an index
// are dropped), as vertex indices in file order. Throws SceneError naming the file, and in ASCII
// files the line, for a malformed or truncated list or an index out of range.
std::vector<std::array<std::uint32_t, 3>> readPlyTriangles(const std::string& path);

}  // namespace raygrid
