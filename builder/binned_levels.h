// The top levels of a large tree, binned. A node with more than SweepParams::binned_above
// references chooses its plane among the boundaries of equal bins per axis (counts of its
// references' clipped bounds: no sorted events), then classifies and clips exactly as the sweep
// does; nodes at or below the threshold, and nodes it would not split, go to the exact sweep.
// It holds 28 bytes a reference (index and clipped bounds) where the sweep's events and indices
// take 52, and it neither sorts nor merges: the top levels were the build's peak and a third of
// its time.
#pragma once

#include <functional>
#include <vector>

#include "builder/sweep_build.h"

namespace kdt::builder {

struct BinnedWork {
  Box3f box;
  std::vector<uint32_t> ids;   // the node's triangles, ascending
  std::vector<Box3f> bounds;   // each one's bounds clipped to BOX (clip_bounds: exact, rounded outward)
};

// Builds the subtree of a node handed to the exact sweep: the node, its depth, its share of the
// progress, the node to fill. Called from any thread.
using ExactSubtree = std::function<void(BinnedWork& w, int depth, double weight, TmpNode& out)>;

// Builds the subtree of W (more than params.binned_above references) into OUT.
void build_binned(const MeshTriangles& tris, const SweepParams& params, BinnedWork& w, int depth,
                  double weight, TmpNode& out, const ExactSubtree& exact);

}  // namespace kdt::builder
