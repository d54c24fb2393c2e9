// kdhardcases' meshes: translated and scaled copies of an input (coordinates computed in double,
// rounded to float), a synthetic closed mesh of slivers and huge-and-tiny triangles, and a binary
// PLY writer for them.
#pragma once

#include <cstddef>
#include <string>

#include "bench/referee/hard_rng.h"
#include "builder/ply_writer.h"
#include "builder/triangle_soup.h"

namespace kdt::referee::hard {

// v' = fl(SCALE * v + TRANSLATE) on every axis, computed in double.
builder::TriangleSoup transformed(const builder::TriangleSoup& soup, double scale, double translate);

// Two closed surfaces, a box of half-size 1000 and an octahedron of radius 700 inside it, each
// repeatedly split 1-to-3 at points near an edge (slivers), near a vertex (triangles of size
// down to 1e-4 next to ones of 1000) or anywhere. Splits keep the surfaces closed and oriented;
// on the box the points stay in the faces' axis planes exactly.
builder::TriangleSoup slivers_and_giants(size_t splits, Rng& rng);

// Binary little-endian PLY through a temporary file (builder/ply_writer.h).
using builder::write_ply;

}  // namespace kdt::referee::hard
