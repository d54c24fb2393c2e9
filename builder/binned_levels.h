// The top levels of a large tree, binned. A node with more than SweepParams::binned_above
// references chooses its plane among the boundaries of equal bins per axis (counts of its
// references' clipped bounds: no sorted events), then classifies and clips exactly as the sweep
// does; nodes at or below the threshold, and nodes it would not split, go to the exact sweep.
// It holds 28 bytes a reference (index and clipped bounds) where the sweep's events and indices
// take 52, and it neither sorts nor merges: the top levels were the build's peak and a third of
// its time.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "builder/large_arrays.h"
#include "builder/sweep_build.h"

namespace kdt::builder {

inline constexpr int kBins = 1024;

// The bins of a node's box: bin b of axis k spans [lo + b / scale, lo + (b + 1) / scale).
struct BinFrame {
  explicit BinFrame(const Box3f& box);
  int bin(int k, float x) const {
    const double b = (double(x) - lo[k]) * scale[k];
    return b <= 0 ? 0 : b >= kBins - 1 ? kBins - 1 : int(b);
  }
  double lo[3], scale[3];
};

// Per axis, how many references have their lower (upper) bound in each bin, and how many in all.
struct BinCounts {
  std::array<std::array<uint32_t, kBins>, 3> lo{}, hi{};
  uint64_t count = 0;
  void add(const BinFrame& frame, const Box3f& bounds) {
    ++count;
    for (int k = 0; k < 3; ++k) ++lo[k][frame.bin(k, bounds.lo[k])], ++hi[k][frame.bin(k, bounds.hi[k])];
  }
  void add(const BinCounts& other);
};

struct BinnedPlane {
  double cost = std::numeric_limits<double>::infinity();
  int axis = -1;  // -1: none
  float pos = 0;
};

// The cheapest bin boundary of a node with box BOX, N references and bin counts H.
BinnedPlane cheapest_boundary(const Box3f& box, uint32_t n, const BinCounts& h, const CostModel& cost);

// Whether a node of N references at DEPTH looks for a binned plane, and whether it takes BEST.
inline bool binned_split_tried(uint64_t n, int depth, const SweepParams& params) {
  return n > params.binned_above && n > params.max_leaf_size && depth < params.max_depth;
}
inline bool binned_split_taken(const BinnedPlane& best, uint64_t n, const SweepParams& params) {
  return best.axis >= 0 && best.cost < params.cost.leaf(uint32_t(n));
}

// Which children of a split at P on axis K a reference with clipped bounds B goes to (kStraddles:
// straddles the plane, to be clipped to each child).
enum BinnedSide : uint8_t { kStraddles = 0, kBelow = 1, kAbove = 2 };
BinnedSide side_of(const Box3f& b, int k, float p);

struct BinnedWork {
  Box3f box;
  LargeVector<uint32_t> ids;   // the node's triangles, ascending
  LargeVector<Box3f> bounds;   // each one's bounds clipped to BOX (clip_bounds: exact, rounded outward)
};

// Builds the subtree of a node handed to the exact sweep: the node, its depth, its share of the
// progress, the node to fill. Called from any thread.
using ExactSubtree = std::function<void(BinnedWork& w, int depth, double weight, TmpNode& out)>;

// Builds the subtree of W (more than params.binned_above references) into OUT.
void build_binned(const MeshTriangles& tris, const SweepParams& params, BinnedWork& w, int depth,
                  double weight, TmpNode& out, const ExactSubtree& exact);

// Builds the subtree of W, binned or exact by its size: what a binned node does with each child.
void build_node(const MeshTriangles& tris, const SweepParams& params, BinnedWork& w, int depth, double weight,
                TmpNode& out, const ExactSubtree& exact);

}  // namespace kdt::builder
