// Small hard scenes made in code for the builder tests.
#pragma once

#include <random>

#include "builder/triangle_soup.h"

namespace kdt::test {

inline void add_triangle(builder::TriangleSoup& s, builder::Vec3f a, builder::Vec3f b, builder::Vec3f c) {
  const uint32_t i = uint32_t(s.vertices.size());
  s.vertices.insert(s.vertices.end(), {a, b, c});
  s.triangles.push_back({i, i + 1, i + 2});
}

// Axis-aligned quad in plane AXIS = C, spanning [u0,u1] x [v0,v1] on the other two axes.
inline void add_quad(builder::TriangleSoup& s, int axis, float c, float u0, float u1, float v0, float v1) {
  const auto p = [&](float u, float v) {
    builder::Vec3f q{};
    q[axis] = c, q[(axis + 1) % 3] = u, q[(axis + 2) % 3] = v;
    return q;
  };
  add_triangle(s, p(u0, v0), p(u1, v0), p(u1, v1));
  add_triangle(s, p(u0, v0), p(u1, v1), p(u0, v1));
}

inline builder::TriangleSoup random_triangles(int count, unsigned seed, float size, float offset = 0) {
  builder::TriangleSoup s;
  s.source = "random";
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f), d(-size, size);
  for (int i = 0; i < count; ++i) {
    const builder::Vec3f c{offset + u(rng), offset + u(rng), offset + u(rng)};
    add_triangle(s, c, {c[0] + d(rng), c[1] + d(rng), c[2] + d(rng)},
                 {c[0] + d(rng), c[1] + d(rng), c[2] + d(rng)});
  }
  return s;
}

// Architectural: a grid of axis-aligned walls, floors and a few slanted ramps, all on shared
// integer planes, so that many triangles lie exactly in candidate split planes.
inline builder::TriangleSoup architectural_grid(int n, float offset = 0) {
  builder::TriangleSoup s;
  s.source = "architectural grid";
  const float o = offset;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; k += 2) {
        add_quad(s, 0, o + float(i), o + float(j), o + float(j + 1), o + float(k), o + float(k + 1));
        add_quad(s, 1, o + float(i), o + float(k), o + float(k + 1), o + float(j), o + float(j + 1));
        if ((i + j + k) % 3 == 0)
          add_quad(s, 2, o + float(i), o + float(j), o + float(j + 1), o + float(k), o + float(k + 1));
      }
  for (int i = 0; i < n; ++i)  // ramps: slanted quads meeting the grid at its lines
    add_triangle(s, {o + float(i), o, o}, {o + float(i + 1), o + float(n), o}, {o + float(i), o + float(n), o + float(n)});
  return s;
}

// Tetrahedra that touch each other only at vertices and edges, tiny and huge triangles mixed.
inline builder::TriangleSoup touching_and_scales() {
  builder::TriangleSoup s;
  s.source = "touching and scales";
  for (int i = 0; i < 6; ++i) {
    const float x = float(i);
    const builder::Vec3f a{x, 0, 0}, b{x + 1, 0, 0}, c{x, 1, 0}, d{x, 0, 1};
    add_triangle(s, a, b, c), add_triangle(s, a, b, d), add_triangle(s, a, c, d), add_triangle(s, b, c, d);
    add_triangle(s, {x + 1, 1, 1}, {x + 2, 1, 1.5f}, {x + 1, 2, 1});  // touches the next one at a vertex
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 6.0f);
  for (int i = 0; i < 60; ++i) {
    const builder::Vec3f c{u(rng), u(rng) / 6, u(rng) / 6};
    add_triangle(s, c, {c[0] + 1e-5f, c[1], c[2]}, {c[0], c[1] + 1e-5f, c[2] + 1e-6f});
  }
  add_triangle(s, {-1e4f, -1e4f, 0.5f}, {1e4f, -1e4f, 0.25f}, {0, 1e4f, 0.75f});
  add_triangle(s, {3, -1e4f, -1e4f}, {3, 1e4f, -1e4f}, {3, 0, 1e4f});
  return s;
}

}  // namespace kdt::test
