// The build's triangles as a view of the mesh: triangle i is face FACES[i] of SOUP, its corners
// read through the shared vertices. 4 bytes a triangle where a copy of the corners took 36: on
// large meshes that copy was a fifth of the build's peak memory.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "builder/triangle_soup.h"

namespace kdt::builder {

using Triangle = std::array<Vec3f, 3>;

class MeshTriangles {
 public:
  MeshTriangles(const TriangleSoup& soup, const std::vector<uint32_t>& faces) : soup_(&soup), faces_(&faces) {}
  size_t size() const { return faces_->size(); }
  bool empty() const { return faces_->empty(); }
  Triangle operator[](size_t i) const {
    const auto& f = soup_->triangles[(*faces_)[i]];
    return {soup_->vertices[f[0]], soup_->vertices[f[1]], soup_->vertices[f[2]]};
  }
  uint32_t face(size_t i) const { return (*faces_)[i]; }

 private:
  const TriangleSoup* soup_;
  const std::vector<uint32_t>* faces_;
};

}  // namespace kdt::builder
