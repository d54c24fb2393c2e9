// refine_mesh IN OUT.ply N: a derived large mesh for issue 20's benchmarks, never stored: every
// triangle of IN cut into N^2 by N - 1 equally spaced lines parallel to each edge (points on
// the edges and inside, at barycentric coordinates (i, j, k) / N), written as binary PLY. An
// edge's points are computed once, from its lower-numbered vertex, and shared by the triangles
// on both sides, so a closed mesh stays closed; the faces keep their orientation. The dragon at
// N = 11 is 105M triangles. Deterministic (double arithmetic in a fixed order, float at output).
#include <array>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "builder/ply_writer.h"
#include "builder/triangle_soup.h"

using namespace kdt;

namespace {

using Vertex = std::array<float, 3>;

Vertex mix(const Vertex& a, const Vertex& b, const Vertex& c, int i, int j, int k, int n) {
  Vertex p;
  for (int x = 0; x < 3; ++x)
    p[x] = float((double(a[x]) * i + double(b[x]) * j + double(c[x]) * k) / double(n));
  return p;
}

struct Refinement {
  const builder::TriangleSoup& mesh;
  int n;
  std::unordered_map<uint64_t, uint32_t> edge_first;  // edge (lo, hi) -> its first point's index
  uint32_t interior_first = 0;                         // the first interior point's index

  static uint64_t key(uint32_t a, uint32_t b) { return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a; }

  // The index of the point at step S of N from vertex A to vertex B (0 < s < n).
  uint32_t edge_point(uint32_t a, uint32_t b, int s) const {
    const uint32_t first = edge_first.at(key(a, b));
    return a < b ? first + uint32_t(s - 1) : first + uint32_t(n - 1 - s);
  }

  // The index of the point (i, j, k) / N of face F (i + j + k = N; corners and edges shared).
  uint32_t point(size_t f, int i, int j, int k) const {
    const auto& t = mesh.triangles[f];
    if (i == n) return t[0];
    if (j == n) return t[1];
    if (k == n) return t[2];
    if (k == 0) return edge_point(t[0], t[1], j);  // on edge v0 -> v1, j steps from v0
    if (i == 0) return edge_point(t[1], t[2], k);
    if (j == 0) return edge_point(t[2], t[0], i);
    // Interior: rows k = 1 .. n-2, j = 1 .. n-1-k.
    const size_t per_face = size_t(n - 1) * size_t(n - 2) / 2;
    size_t local = 0;
    for (int row = 1; row < k; ++row) local += size_t(n - 1 - row);
    local += size_t(j - 1);
    return interior_first + uint32_t(f * per_face + local);
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s IN OUT.ply N\n", argv[0]);
    return 2;
  }
  try {
    const builder::TriangleSoup mesh = builder::load_mesh(argv[1]);
    const int n = std::stoi(argv[3]);
    if (n < 1 || n > 64) throw std::invalid_argument("N must be 1 to 64");
    Refinement r{mesh, n, {}, 0};
    std::vector<Vertex> points(mesh.vertices.begin(), mesh.vertices.end());
    for (const auto& t : mesh.triangles)
      for (int e = 0; e < 3; ++e) {
        const uint32_t a = t[e], b = t[(e + 1) % 3];
        if (!r.edge_first.emplace(Refinement::key(a, b), uint32_t(points.size())).second) continue;
        const uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
        for (int s = 1; s < n; ++s) points.push_back(mix(mesh.vertices[lo], mesh.vertices[hi], mesh.vertices[hi], n - s, s, 0, n));
      }
    r.interior_first = uint32_t(points.size());
    for (const auto& t : mesh.triangles)
      for (int k = 1; k <= n - 2; ++k)
        for (int j = 1; j <= n - 1 - k; ++j)
          points.push_back(mix(mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]], n - j - k, j, k, n));
    const size_t faces = mesh.triangles.size() * size_t(n) * size_t(n);
    if (faces > builder::kMaxTriangles || points.size() > size_t(INT32_MAX)) throw std::length_error("too many triangles");
    const std::string out = argv[2];
    builder::PlyWriter file(out, points, faces,
                            "derived: " + mesh.source + " refined by bench/refine_mesh, N = " + std::to_string(n));
    auto face = [&](uint32_t a, uint32_t b, uint32_t c) { file.face(a, b, c); };
    for (size_t f = 0; f < mesh.triangles.size(); ++f) {
      // Rows of the corner-v2 direction: k = 0 .. n-1; in each, "up" triangles (i, j, k),
      // (i-1, j+1, k), (i-1, j, k+1) and "down" ones, all with the face's orientation.
      for (int k = 0; k < n; ++k)
        for (int j = 0; j < n - k; ++j) {
          const int i = n - j - k;
          face(r.point(f, i, j, k), r.point(f, i - 1, j + 1, k), r.point(f, i - 1, j, k + 1));
          if (j + 1 < n - k)
            face(r.point(f, i - 1, j + 1, k), r.point(f, i - 2, j + 1, k + 1), r.point(f, i - 1, j, k + 1));
        }
      if (f % 100000 == 0) std::fprintf(stderr, "refine_mesh: %zu of %zu faces\n", f, mesh.triangles.size());
    }
    file.commit();
    std::fprintf(stderr, "refine_mesh: %s: %zu vertices, %zu triangles\n", out.c_str(), points.size(), faces);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "refine_mesh: %s\n", e.what());
    return 1;
  }
  return 0;
}
