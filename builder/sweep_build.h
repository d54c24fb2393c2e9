// The SAH kd-tree recursion: Wald & Havran's O(N log N) event sweep with perfect splits.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <vector>

#include "builder/clip_box.h"
#include "builder/mesh_triangles.h"
#include "builder/sah_cost.h"
#include "builder/tmp_tree.h"

namespace kdt::builder {

struct SweepParams {
  CostModel cost;
  uint32_t max_leaf_size = 1;  // nodes with at most this many triangles become leaves
  int max_depth = 0;           // nodes at this depth become leaves (root = 0)
  // Nodes with more references choose their plane binned (builder/binned_levels.h); 0: never.
  uint32_t binned_above = 0;
  // Build in parts of at most this many references held at once (builder/parts_build.h), where
  // the mesh has more and the binned levels are on; 0: in one go.
  uint64_t part_refs = 0;
  std::function<void(double)> progress;  // fraction done, called from any thread, serialised
};

// Builds the tree over TRIS (non-degenerate) inside ROOT_BOX (which must contain them all).
// Runs on the calling thread's TBB arena; the result does not depend on the number of threads.
// PARTS, if given, says how a build in parts went (left alone when the build was in one go).
struct PartsReport;
std::unique_ptr<TmpNode> sweep_build(const MeshTriangles& tris, const Box3f& root_box,
                                     const SweepParams& params, PartsReport* parts = nullptr);

}  // namespace kdt::builder
