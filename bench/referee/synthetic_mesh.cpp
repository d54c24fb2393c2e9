#include "bench/referee/synthetic_mesh.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace kdt::referee::hard {
namespace {

void add_box(builder::TriangleSoup& soup, float h) {
  const uint32_t base = uint32_t(soup.vertices.size());
  for (int i = 0; i < 8; ++i) soup.vertices.push_back({i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h});
  // Two outward triangles per face (vertex bit i = axis i positive).
  const uint32_t faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& f : faces) {
    soup.triangles.push_back({base + f[0], base + f[1], base + f[2]});
    soup.triangles.push_back({base + f[0], base + f[2], base + f[3]});
  }
}

void add_octahedron(builder::TriangleSoup& soup, float r) {
  const uint32_t b = uint32_t(soup.vertices.size());
  soup.vertices.insert(soup.vertices.end(), {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}});
  const uint32_t t[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (const auto& f : t) soup.triangles.push_back({b + f[0], b + f[1], b + f[2]});
}

}  // namespace

builder::TriangleSoup transformed(const builder::TriangleSoup& soup, double scale, double translate) {
  builder::TriangleSoup out = soup;
  for (auto& v : out.vertices)
    for (float& x : v) x = float(scale * double(x) + translate);
  return out;
}

builder::TriangleSoup slivers_and_giants(size_t splits, Rng& rng) {
  builder::TriangleSoup soup;
  soup.source = "slivers and giants";
  add_box(soup, 1000);
  add_octahedron(soup, 700);
  for (size_t s = 0; s < splits; ++s) {
    const uint32_t prim = rng.below(uint32_t(soup.triangles.size()));
    const auto t = soup.triangles[prim];
    double w[3];
    const uint32_t kind = rng.below(3);
    if (kind == 0) {  // near an edge: a sliver
      w[2] = std::pow(10.0, -rng.uniform(3, 6));
      w[0] = rng.uniform() * (1 - w[2]);
      w[1] = 1 - w[2] - w[0];
    } else if (kind == 1) {  // near a vertex: tiny triangles beside huge ones
      w[1] = std::pow(10.0, -rng.uniform(3, 7)), w[2] = std::pow(10.0, -rng.uniform(3, 7));
      w[0] = 1 - w[1] - w[2];
    } else {
      w[0] = rng.uniform(), w[1] = rng.uniform() * (1 - w[0]), w[2] = 1 - w[0] - w[1];
    }
    const uint32_t r = rng.below(3);  // which corner gets which weight
    builder::Vec3f p;
    for (int k = 0; k < 3; ++k) {
      const float a = soup.vertices[t[r]][k], b = soup.vertices[t[(r + 1) % 3]][k], c = soup.vertices[t[(r + 2) % 3]][k];
      // A coordinate the three corners share is copied, so points stay in axis planes exactly.
      p[k] = a == b && b == c ? a : float(w[0] * a + w[1] * b + w[2] * c);
    }
    const uint32_t ip = uint32_t(soup.vertices.size());
    soup.vertices.push_back(p);
    soup.triangles[prim] = {t[0], t[1], ip};
    soup.triangles.push_back({t[1], t[2], ip});
    soup.triangles.push_back({t[2], t[0], ip});
  }
  return soup;
}

}  // namespace kdt::referee::hard
