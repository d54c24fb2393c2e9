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

void split(const MeshTriangles& tris, BinnedWork& w, const BinnedPlane& s, BinnedWork& left, BinnedWork& right) {
  const size_t n = w.ids.size();
  const int k = s.axis;
  left.box = right.box = w.box;
  left.box.hi[k] = s.pos;
  right.box.lo[k] = s.pos;
  std::vector<uint8_t> side(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kGrain), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) side[i] = side_of(w.bounds[i], k, s.pos);
  });
  // Straddlers clipped to each child, kept where their piece reaches off the plane (as the sweep
  // keeps them): bit 0 left, bit 1 right.
  std::vector<uint32_t> straddlers;
  for (size_t i = 0; i < n; ++i)
    if (side[i] == kStraddles) straddlers.push_back(uint32_t(i));
  const size_t ns = straddlers.size();
  std::vector<std::array<Box3f, 2>> pieces(ns);
  std::vector<uint8_t> in_child(ns);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, ns, 1024), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t j = r.begin(); j < r.end(); ++j) {
      const Triangle t = tris[w.ids[straddlers[j]]];
      in_child[j] = uint8_t(straddler_pieces(t[0], t[1], t[2], left.box, right.box, k, s.pos, pieces[j].data()));
    }
  });
  size_t count[2] = {0, 0};
  for (size_t i = 0, j = 0; i < n; ++i) {
    const uint8_t bits = side[i] == kStraddles ? in_child[j++] : side[i];
    count[0] += bits & 1, count[1] += (bits >> 1) & 1;
  }
  left.ids.reserve(count[0]), left.bounds.reserve(count[0]);
  right.ids.reserve(count[1]), right.bounds.reserve(count[1]);
  for (size_t i = 0, j = 0; i < n; ++i) {
    if (side[i] != kStraddles) {
      BinnedWork& c = side[i] == kBelow ? left : right;
      c.ids.push_back(w.ids[i]), c.bounds.push_back(w.bounds[i]);
      continue;
    }
    if (in_child[j] & 1) left.ids.push_back(w.ids[i]), left.bounds.push_back(pieces[j][0]);
    if (in_child[j] & 2) right.ids.push_back(w.ids[i]), right.bounds.push_back(pieces[j][1]);
    ++j;
  }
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
