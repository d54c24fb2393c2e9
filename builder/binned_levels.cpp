#include "builder/binned_levels.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>
#include <limits>

namespace kdt::builder {
namespace {

constexpr size_t kGrain = size_t(1) << 14;

// Integer counts: the sum is the same in any order, so the plane never depends on the threads.
BinCounts count_bins(const BinnedWork& w) {
  const BinFrame frame(w.box);
  tbb::enumerable_thread_specific<BinCounts> parts;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, w.bounds.size(), kGrain), [&](const tbb::blocked_range<size_t>& r) {
    BinCounts& h = parts.local();
    for (size_t i = r.begin(); i < r.end(); ++i) h.add(frame, w.bounds[i]);
  });
  BinCounts sum;
  for (const BinCounts& h : parts) sum.add(h);
  return sum;
}

}  // namespace

BinFrame::BinFrame(const Box3f& box) {
  for (int k = 0; k < 3; ++k) {
    lo[k] = box.lo[k];
    const double extent = double(box.hi[k]) - lo[k];
    scale[k] = extent > 0 ? kBins / extent : 0;
  }
}

void BinCounts::add(const BinCounts& other) {
  count += other.count;
  for (int k = 0; k < 3; ++k)
    for (int b = 0; b < kBins; ++b) lo[k][b] += other.lo[k][b], hi[k][b] += other.hi[k][b];
}

// The cheapest bin boundary: N_L = references whose lower bound lies in a bin below it, N_R =
// upper bound in a bin above it (a reference that touches the boundary may count on the wrong
// side: the plane's choice is estimated, its classification below is exact).
BinnedPlane cheapest_boundary(const Box3f& box, uint32_t n, const BinCounts& h, const CostModel& cost) {
  const double dims[3] = {double(box.hi[0]) - double(box.lo[0]), double(box.hi[1]) - double(box.lo[1]),
                          double(box.hi[2]) - double(box.lo[2])};
  const double area = half_area(dims[0], dims[1], dims[2]);
  BinnedPlane best;
  if (!(area > 0)) return best;
  for (int k = 0; k < 3; ++k) {
    if (!(dims[k] > 0)) continue;
    const SplitAreas areas(dims, k);
    uint32_t n_left = 0, n_right = n;
    float previous = box.lo[k];
    for (int j = 1; j < kBins; ++j) {
      n_left += h.lo[k][j - 1];
      n_right -= h.hi[k][j - 1];
      const float p = float(double(box.lo[k]) + dims[k] * j / kBins);
      if (!(p > previous && p < box.hi[k])) continue;
      previous = p;
      const double c = cost.split(areas.fraction(double(p) - double(box.lo[k])),
                                  areas.fraction(double(box.hi[k]) - double(p)), n_left, n_right);
      if (c < best.cost) best = {c, k, p};
    }
  }
  return best;
}

// The sweep's rule on the clipped bounds (builder/sweep_build.cpp, split_node): ends at or before
// the plane left, starts at or after it right, across it both. A triangle flat in the plane goes
// left: the binned levels' own choice (the sweep takes the cheaper side; the bin counts above
// count it on the right, one of the estimate's boundary errors).
BinnedSide side_of(const Box3f& b, int k, float p) {
  if (b.lo[k] == b.hi[k]) return b.lo[k] <= p ? kBelow : kAbove;
  if (b.hi[k] <= p) return kBelow;
  if (b.lo[k] >= p) return kAbove;
  return kStraddles;
}

namespace {

// Blocks of references, each classified, clipped, counted and then written by one task: the
// children keep their references in the parent's order whatever the threads.
void split(const MeshTriangles& tris, BinnedWork& w, const BinnedPlane& s, BinnedWork& left, BinnedWork& right) {
  const size_t n = w.ids.size(), blocks = (n + kGrain - 1) / kGrain;
  const int k = s.axis;
  left.box = right.box = w.box;
  left.box.hi[k] = s.pos;
  right.box.lo[k] = s.pos;
  // Per reference, the children it goes to (bit 0 left, bit 1 right); per block, the pieces of
  // its straddlers (clipped to each child, kept where they reach off the plane, as the sweep
  // keeps them) and how many references it gives each child.
  std::vector<uint8_t> to(n);
  std::vector<std::vector<std::array<Box3f, 2>>> pieces(blocks);
  std::vector<std::array<size_t, 2>> at(blocks + 1, {0, 0});
  const auto each_block = [&](const auto& body) {
    tbb::parallel_for(size_t(0), blocks, [&](size_t b) { body(b, b * kGrain, std::min(n, (b + 1) * kGrain)); });
  };
  each_block([&](size_t b, size_t begin, size_t end) {
    size_t count[2] = {0, 0};
    for (size_t i = begin; i < end; ++i) {
      uint8_t bits = side_of(w.bounds[i], k, s.pos);
      if (bits == kStraddles) {
        const Triangle t = tris[w.ids[i]];
        std::array<Box3f, 2>& piece = pieces[b].emplace_back();
        bits = uint8_t(straddler_pieces(t[0], t[1], t[2], left.box, right.box, k, s.pos, piece.data()));
      }
      to[i] = bits;
      count[0] += bits & 1, count[1] += bits >> 1;
    }
    at[b + 1] = {count[0], count[1]};
  });
  for (size_t b = 0; b < blocks; ++b) at[b + 1][0] += at[b][0], at[b + 1][1] += at[b][1];
  left.ids.resize(at[blocks][0]), left.bounds.resize(at[blocks][0]);
  right.ids.resize(at[blocks][1]), right.bounds.resize(at[blocks][1]);
  each_block([&](size_t b, size_t begin, size_t end) {
    size_t next[2] = {at[b][0], at[b][1]}, j = 0;
    for (size_t i = begin; i < end; ++i) {
      const bool straddles = side_of(w.bounds[i], k, s.pos) == kStraddles;
      const uint32_t id = w.ids[i];
      if (to[i] & 1) left.ids[next[0]] = id, left.bounds[next[0]++] = straddles ? pieces[b][j][0] : w.bounds[i];
      if (to[i] & 2) right.ids[next[1]] = id, right.bounds[next[1]++] = straddles ? pieces[b][j][1] : w.bounds[i];
      j += straddles;
    }
  });
  LargeVector<uint32_t>().swap(w.ids);
  LargeVector<Box3f>().swap(w.bounds);
}

}  // namespace

void build_binned(const MeshTriangles& tris, const SweepParams& params, BinnedWork& w, int depth, double weight,
                  TmpNode& out, const ExactSubtree& exact) {
  const uint32_t n = uint32_t(w.ids.size());
  BinnedPlane best;
  if (binned_split_tried(n, depth, params)) best = cheapest_boundary(w.box, n, count_bins(w), params.cost);
  if (!binned_split_taken(best, n, params)) return exact(w, depth, weight, out);

  BinnedWork left, right;
  split(tris, w, best, left, right);
  TmpNode* kids = make_inner(out, best.axis, best.pos);
  const double wl = share_below(weight, left.ids.size(), right.ids.size());
  tbb::parallel_invoke([&] { build_node(tris, params, left, depth + 1, wl, kids[0], exact); },
                       [&] { build_node(tris, params, right, depth + 1, weight - wl, kids[1], exact); });
}

void build_node(const MeshTriangles& tris, const SweepParams& params, BinnedWork& w, int depth, double weight,
                TmpNode& out, const ExactSubtree& exact) {
  if (w.ids.size() > params.binned_above) build_binned(tris, params, w, depth, weight, out, exact);
  else exact(w, depth, weight, out);
}

}  // namespace kdt::builder
