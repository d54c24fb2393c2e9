// Procedural axis-aligned meshes: closed boxes whose faces are k x k grids of triangles, so that
// split planes placed at vertex coordinates hold whole faces (triangles in split planes).
#pragma once

#include <array>
#include <map>

#include "builder/triangle_soup.h"

namespace kdt::test {

// Appends the closed box [lo, hi] with each face split into K x K quads (2 triangles each),
// vertices shared, outward orientation.
inline void add_grid_box(builder::TriangleSoup& soup, std::array<float, 3> lo, std::array<float, 3> hi, int k) {
  std::map<std::array<float, 3>, uint32_t> index;
  auto vertex = [&](std::array<float, 3> p) {
    auto [it, fresh] = index.emplace(p, uint32_t(soup.vertices.size()));
    if (fresh) soup.vertices.push_back(p);
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      auto point = [&](int i, int j) {
        std::array<float, 3> p;
        p[axis] = side ? hi[axis] : lo[axis];
        p[u] = lo[u] + (hi[u] - lo[u]) * float(i) / float(k);
        p[v] = lo[v] + (hi[v] - lo[v]) * float(j) / float(k);
        return vertex(p);
      };
      for (int i = 0; i < k; ++i) {
        for (int j = 0; j < k; ++j) {
          const uint32_t a = point(i, j), b = point(i + 1, j), c = point(i + 1, j + 1), d = point(i, j + 1);
          if (side) {
            soup.triangles.push_back({a, b, c});
            soup.triangles.push_back({a, c, d});
          } else {
            soup.triangles.push_back({a, c, b});
            soup.triangles.push_back({a, d, c});
          }
        }
      }
    }
  }
}

// Three boxes whose faces lie in common planes (x = 1, y = 1, z = 1, ...).
inline builder::TriangleSoup box_city() {
  builder::TriangleSoup soup;
  soup.source = "box_city";
  add_grid_box(soup, {0, 0, 0}, {1, 1, 1}, 4);
  add_grid_box(soup, {2, 0, 0}, {3, 1, 2}, 3);
  add_grid_box(soup, {0.5f, 2, 0.5f}, {1.5f, 3, 1.5f}, 2);
  add_grid_box(soup, {1, 1, 1}, {2, 2, 2}, 2);
  return soup;
}

}  // namespace kdt::test
