// Triangles as loaded from a mesh: the builder's input.
#pragma once

#include <array>
#include <stdexcept>
#include <cstdint>
#include <string>
#include <vector>

namespace kdt::builder {

using Vec3f = std::array<float, 3>;

// Triangles in mesh face order (polygons split as fans, in file order, into consecutive
// triangles), with vertices shared by index so that shared edges are recognisable.
struct TriangleSoup {
  std::vector<Vec3f> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
  std::string source;  // the file it came from, for messages
};

// Reads OBJ, PLY, OFF or STL through OpenMesh. Throws InputError naming the file and the problem
// (unreadable, empty, non-finite coordinate, index out of range).
TriangleSoup load_mesh(const std::string& path);

// Checks a soup the way load_mesh does (for soups made in code). Throws InputError.
void check_soup(const TriangleSoup& soup);

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace kdt::builder
