// Mesh input through OpenMesh (the only translation unit that includes it).
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <fstream>
#include <string>

#include "builder/triangle_soup.h"

namespace kdt::builder {
namespace {

using Mesh = OpenMesh::PolyMesh_ArrayKernelT<>;

// OpenMesh reports problems (and harmless notes such as duplicated non-manifold vertices) on its
// own streams; we report our own errors, so keep its streams quiet while reading.
struct QuietOpenMesh {
  QuietOpenMesh() { omerr().disable(), omlog().disable(), omout().disable(); }
  ~QuietOpenMesh() { omerr().enable(), omlog().enable(), omout().enable(); }
};

}  // namespace

TriangleSoup load_mesh(const std::string& path) {
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw InputError(path + ": cannot open the file");
  }
  Mesh mesh;
  bool read_ok;
  {
    QuietOpenMesh quiet;
    OpenMesh::IO::Options options;
    read_ok = OpenMesh::IO::read_mesh(mesh, path, options);
  }
  if (!read_ok)
    throw InputError(path + ": not a readable mesh (OpenMesh reads OBJ, PLY, OFF and STL; "
                     "the format is unknown or the file is damaged)");

  TriangleSoup soup;
  soup.source = path;
  soup.vertices.reserve(mesh.n_vertices());
  for (const auto vh : mesh.vertices()) {
    const auto& p = mesh.point(vh);
    soup.vertices.push_back({p[0], p[1], p[2]});
  }
  soup.triangles.reserve(mesh.n_faces());
  uint32_t fan[256];
  for (const auto fh : mesh.faces()) {
    // The face's vertices in file order (OpenMesh starts the cycle at the file's first vertex);
    // a polygon becomes the fan (v0, vi, vi+1), consecutive triangles in file order.
    int n = 0;
    for (const auto vh : mesh.fv_range(fh)) {
      if (n == 256) throw InputError(path + ": a face has more than 256 vertices");
      fan[n++] = uint32_t(vh.idx());
    }
    for (int i = 1; i + 1 < n; ++i) soup.triangles.push_back({fan[0], fan[i], fan[i + 1]});
  }
  check_soup(soup);
  return soup;
}

}  // namespace kdt::builder
