// Per node: sweep the three sorted event lists for the cheapest plane (SAH), classify the
// triangles, carry the events of one-sided triangles over in order, clip the straddling ones
// exactly to each child box and merge their new, sorted events in. Subtrees run in parallel.
#include "builder/sweep_build.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "builder/binned_levels.h"
#include "builder/compact_subtree.h"
#include "builder/events.h"

namespace kdt::builder {
namespace {

// Sizes above which work is split between threads. They only decide how work is scheduled,
// never what is computed: every result is the same as the sequential one.
constexpr size_t kParallelSubtree = 1024;
constexpr size_t kParallelAxes = 32768;
constexpr size_t kParallelClip = 4096;

enum Side : uint8_t { kBoth = 0, kLeft = 1, kRight = 2 };

using EventList = std::vector<uint64_t>;

struct NodeWork {
  Box3f box;
  std::vector<uint32_t> ids;      // triangles of the node (indices into tris), ascending
  EventList ev[3];                // sorted events per axis, local indices into ids
};

struct Split {
  double cost = std::numeric_limits<double>::infinity();
  int axis = -1;
  float pos = 0;
  bool planar_left = true;
};

class Builder {
 public:
  Builder(const MeshTriangles& tris, const SweepParams& params)
      : tris_(tris), params_(params) {}

  // Builds the subtree of W into OUT.
  void build(NodeWork& w, int depth, double weight, TmpNode& out) {
    const uint32_t n = uint32_t(w.ids.size());
    Split best;
    if (n > params_.max_leaf_size && depth < params_.max_depth) best = find_split(w);
    if (best.axis < 0 || !(best.cost < params_.cost.leaf(n))) return make_leaf(w, weight, out);

    NodeWork left, right;
    split_node(w, best, left, right);
    TmpNode* kids = make_inner(out, best.axis, best.pos);
    const double wl = share_below(weight, left.ids.size(), right.ids.size());
    const double wr = weight - wl;
    if (n >= kParallelSubtree) {
      tbb::parallel_invoke([&] { build(left, depth + 1, wl, kids[0]); },
                           [&] { build(right, depth + 1, wr, kids[1]); });
    } else {
      build(left, depth + 1, wl, kids[0]);
      build(right, depth + 1, wr, kids[1]);
    }
  }

 private:
  void make_leaf(NodeWork& w, double weight, TmpNode& leaf) {
    leaf.ref_count = uint32_t(w.ids.size());
    if (leaf.ref_count > 0) {
      leaf.refs = std::make_unique_for_overwrite<uint32_t[]>(leaf.ref_count);
      std::copy(w.ids.begin(), w.ids.end(), leaf.refs.get());
    }
    std::vector<uint32_t>().swap(w.ids);
    for (auto& e : w.ev) EventList().swap(e);
    report(weight);
  }

  void report(double weight) {
    if (!params_.progress) return;
    constexpr double kScale = 1e9;
    const uint64_t add = uint64_t(weight * kScale);
    const uint64_t done = done_.fetch_add(add) + add;
    uint64_t next = next_report_.load();
    if (done < next) return;
    std::lock_guard lock(progress_mutex_);
    if (done < next_report_.load()) return;
    next_report_.store(done + uint64_t(kScale / 500));
    params_.progress(std::min(1.0, double(done) / kScale));
  }

  Split find_split(const NodeWork& w) const {
    if (!(half_area(w.box) > 0)) return {};  // a box without area: nothing to gain
    Split per_axis[3];
    const auto sweep_axis = [&](int k) { sweep(w, k, per_axis[k]); };
    if (w.ids.size() >= kParallelAxes)
      tbb::parallel_invoke([&] { sweep_axis(0); }, [&] { sweep_axis(1); }, [&] { sweep_axis(2); });
    else
      for (int k = 0; k < 3; ++k) sweep_axis(k);
    Split best;  // ties go to the lower axis, as in a sequential sweep over x, y, z
    for (const Split& s : per_axis)
      if (s.cost < best.cost) best = s;
    return best;
  }

  // Wald & Havran's sweep over the events of one axis. At each candidate position p:
  // N_L = triangles with lower bound < p, N_R = upper bound > p, N_P = flat at p (planar).
  // Planes on the node boundary are not candidates (they would not divide the node).
  void sweep(const NodeWork& w, int k, Split& best) const {
    const Box3f& box = w.box;
    if (!(box.lo[k] < box.hi[k])) return;
    const double dims[3] = {double(box.hi[0]) - double(box.lo[0]),
                            double(box.hi[1]) - double(box.lo[1]),
                            double(box.hi[2]) - double(box.lo[2])};
    const double area = half_area(dims[0], dims[1], dims[2]);
    const uint32_t lo_bits = order_bits(box.lo[k]), hi_bits = order_bits(box.hi[k]);
    const EventList& ev = w.ev[k];
    uint32_t n_left = 0, n_right = uint32_t(w.ids.size());
    const size_t m = ev.size();
    size_t i = 0;
    while (i < m) {
      const uint32_t pos_bits = event_pos_bits(ev[i]);
      uint32_t ends = 0, planars = 0, starts = 0;
      while (i < m && event_pos_bits(ev[i]) == pos_bits && event_type(ev[i]) == EventType::kEnd) ++ends, ++i;
      while (i < m && event_pos_bits(ev[i]) == pos_bits && event_type(ev[i]) == EventType::kPlanar) ++planars, ++i;
      while (i < m && event_pos_bits(ev[i]) == pos_bits && event_type(ev[i]) == EventType::kStart) ++starts, ++i;
      n_right -= planars + ends;
      if (pos_bits > lo_bits && pos_bits < hi_bits) {
        const float p = from_order_bits(pos_bits);
        double dl[3] = {dims[0], dims[1], dims[2]}, dr[3] = {dims[0], dims[1], dims[2]};
        dl[k] = double(p) - double(box.lo[k]);
        dr[k] = double(box.hi[k]) - double(p);
        const double p_left = half_area(dl[0], dl[1], dl[2]) / area;
        const double p_right = half_area(dr[0], dr[1], dr[2]) / area;
        const double planar_left = params_.cost.split(p_left, p_right, n_left + planars, n_right);
        const double planar_right = params_.cost.split(p_left, p_right, n_left, n_right + planars);
        const bool left = planar_left <= planar_right;
        const double cost = left ? planar_left : planar_right;
        if (cost < best.cost) best = {cost, k, p, left};
      }
      n_left += starts + planars;
    }
  }

  void split_node(NodeWork& w, const Split& s, NodeWork& left, NodeWork& right) {
    const uint32_t n = uint32_t(w.ids.size());
    const int k = s.axis;
    const uint32_t p_bits = order_bits(s.pos);

    // Classify by the clipped bounds [lo, hi] on axis k, exactly as the sweep counted (Wald &
    // Havran): hi <= p (ends at or before the plane) left only, lo >= p (starts at or after it)
    // right only, lo = hi = p (flat in the plane) the side the sweep chose, lo < p < hi both.
    // A triangle that only touches the plane from one side stays on that side: rays crossing
    // the plane visit both cells with closed intervals and find it there.
    std::vector<uint8_t> side(n, kBoth);
    for (uint64_t e : w.ev[k]) {
      const uint32_t l = event_local(e), pb = event_pos_bits(e);
      switch (event_type(e)) {
        case EventType::kEnd:
          if (pb <= p_bits) side[l] = kLeft;
          break;
        case EventType::kStart:
          if (pb >= p_bits) side[l] = kRight;
          break;
        case EventType::kPlanar:
          if (pb < p_bits) side[l] = kLeft;
          else if (pb > p_bits) side[l] = kRight;
          else side[l] = s.planar_left ? kLeft : kRight;
          break;
      }
    }

    left.box = right.box = w.box;
    left.box.hi[k] = s.pos;
    right.box.lo[k] = s.pos;

    // Clip the straddling triangles to both children. Their exact extent crosses the plane
    // (clip_bounds gives the exact float floor and ceiling, so lo < p < hi holds exactly), so
    // each side keeps a piece that reaches off the plane; a side whose piece came out empty or
    // flat in the plane would need no reference and is dropped, as Wald & Havran do.
    std::vector<uint32_t> straddlers;
    for (uint32_t l = 0; l < n; ++l)
      if (side[l] == kBoth) straddlers.push_back(l);
    const size_t ns = straddlers.size();
    std::vector<Box3f> left_bounds(ns), right_bounds(ns);
    std::vector<uint8_t> in_child(ns);  // bit 0: left, bit 1: right
    const auto clip_range = [&](size_t begin, size_t end) {
      for (size_t j = begin; j < end; ++j) {
        const Triangle t = tris_[w.ids[straddlers[j]]];
        uint8_t bits = 0;
        if (clip_bounds(t[0], t[1], t[2], left.box, left_bounds[j]) && left_bounds[j].lo[k] < s.pos)
          bits |= 1;
        if (clip_bounds(t[0], t[1], t[2], right.box, right_bounds[j]) && right_bounds[j].hi[k] > s.pos)
          bits |= 2;
        in_child[j] = bits;
      }
    };
    if (ns >= kParallelClip)
      tbb::parallel_for(tbb::blocked_range<size_t>(0, ns, 512),
                        [&](const tbb::blocked_range<size_t>& r) { clip_range(r.begin(), r.end()); });
    else
      clip_range(0, ns);

    // Child indices, in the parent's order (so the carried-over events stay sorted).
    constexpr uint32_t kNone = ~0u;
    std::vector<uint32_t> left_index(n, kNone), right_index(n, kNone);
    for (uint32_t l = 0, j = 0; l < n; ++l) {
      bool to_left = side[l] == kLeft, to_right = side[l] == kRight;
      if (side[l] == kBoth) {
        to_left = in_child[j] & 1;
        to_right = in_child[j] & 2;
        ++j;
      }
      if (to_left) left_index[l] = uint32_t(left.ids.size()), left.ids.push_back(w.ids[l]);
      if (to_right) right_index[l] = uint32_t(right.ids.size()), right.ids.push_back(w.ids[l]);
    }

    const auto events_of_axis = [&](int axis) {
      // New events of the clipped straddlers, sorted.
      EventList fresh[2];
      for (size_t j = 0; j < ns; ++j) {
        const uint32_t l = straddlers[j];
        if (in_child[j] & 1) add_events(left_bounds[j], axis, left_index[l], fresh[0]);
        if (in_child[j] & 2) add_events(right_bounds[j], axis, right_index[l], fresh[1]);
      }
      for (auto& f : fresh) std::sort(f.begin(), f.end());
      // Each child's list is allocated once: the carried-over events of one-sided triangles
      // (in order, renumbered) are written to its tail, then merged forward with the fresh ones
      // (the write position never passes the read position).
      size_t kept[2] = {0, 0};
      for (uint64_t e : w.ev[axis]) {
        const uint8_t sd = side[event_local(e)];
        if (sd != kBoth) ++kept[sd - 1];
      }
      EventList* out[2] = {&left.ev[axis], &right.ev[axis]};
      size_t fill[2] = {fresh[0].size(), fresh[1].size()};
      for (int c = 0; c < 2; ++c) out[c]->resize(fresh[c].size() + kept[c]);
      for (uint64_t e : w.ev[axis]) {
        const uint32_t l = event_local(e);
        if (side[l] == kLeft) (*out[0])[fill[0]++] = with_local(e, left_index[l]);
        else if (side[l] == kRight) (*out[1])[fill[1]++] = with_local(e, right_index[l]);
      }
      EventList().swap(w.ev[axis]);
      for (int c = 0; c < 2; ++c) {
        EventList& o = *out[c];
        const EventList& f = fresh[c];
        size_t i = f.size(), j = 0, wpos = 0;
        while (j < f.size()) o[wpos++] = (i < o.size() && o[i] < f[j]) ? o[i++] : f[j++];
      }
    };
    if (n >= kParallelAxes)
      tbb::parallel_invoke([&] { events_of_axis(0); }, [&] { events_of_axis(1); },
                           [&] { events_of_axis(2); });
    else
      for (int axis = 0; axis < 3; ++axis) events_of_axis(axis);
    std::vector<uint32_t>().swap(w.ids);
  }

  static void add_events(const Box3f& b, int axis, uint32_t local, EventList& out) {
    if (b.lo[axis] == b.hi[axis]) {
      out.push_back(make_event(b.lo[axis], EventType::kPlanar, local));
    } else {
      out.push_back(make_event(b.lo[axis], EventType::kStart, local));
      out.push_back(make_event(b.hi[axis], EventType::kEnd, local));
    }
  }

  const MeshTriangles& tris_;
  const SweepParams& params_;
  std::atomic<uint64_t> done_{0}, next_report_{0};
  std::mutex progress_mutex_;
};

// The sorted events of one axis of triangles with bounds BOUNDS (local index = position).
// Keys are unique, so any sort gives the same order.
void events_of_bounds(const std::vector<Box3f>& bounds, int axis, EventList& ev) {
  ev.clear();
  ev.reserve(2 * bounds.size());
  for (uint32_t t = 0; t < uint32_t(bounds.size()); ++t) {
    const Box3f& b = bounds[t];
    if (b.lo[axis] == b.hi[axis]) {
      ev.push_back(make_event(b.lo[axis], EventType::kPlanar, t));
    } else {
      ev.push_back(make_event(b.lo[axis], EventType::kStart, t));
      ev.push_back(make_event(b.hi[axis], EventType::kEnd, t));
    }
  }
  tbb::parallel_sort(ev.begin(), ev.end());
}

// A node of the binned levels as the sweep takes it: the same triangles and, from their clipped
// bounds, the events the sweep would have carried down to it (clipping a one-sided triangle to
// the child's box gives the bounds it had in the parent's).
NodeWork to_events(BinnedWork& w) {
  NodeWork node;
  node.box = w.box;
  node.ids = std::move(w.ids);
  tbb::parallel_invoke([&] { events_of_bounds(w.bounds, 0, node.ev[0]); },
                       [&] { events_of_bounds(w.bounds, 1, node.ev[1]); },
                       [&] { events_of_bounds(w.bounds, 2, node.ev[2]); });
  std::vector<Box3f>().swap(w.bounds);
  return node;
}

}  // namespace

std::unique_ptr<TmpNode> sweep_build(const MeshTriangles& tris, const Box3f& root_box,
                                     const SweepParams& params) {
  if (tris.size() > kMaxLocalIndex) throw std::length_error("kdbuild: too many triangles");
  Builder builder(tris, params);
  NodeWork root;
  root.box = root_box;
  root.ids.resize(tris.size());
  for (uint32_t t = 0; t < uint32_t(tris.size()); ++t) root.ids[t] = t;
  // Root events: the triangles' bounds inside the root box (their vertex bounds when the box
  // contains them), sorted once per axis. Keys are unique, so any sort gives the same order.
  std::vector<Box3f> bounds(tris.size());
  std::vector<uint8_t> inside(tris.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tris.size(), 4096),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t t = r.begin(); t < r.end(); ++t) {
                        const Triangle tri = tris[t];
                        inside[t] = clip_bounds(tri[0], tri[1], tri[2], root_box, bounds[t]);
                      }
                    });
  for (size_t t = 0; t < tris.size(); ++t)
    if (!inside[t]) throw std::logic_error("sweep_build: a triangle lies outside the root box");
  std::vector<uint8_t>().swap(inside);
  auto tree = std::make_unique<TmpNode>();
  if (params.binned_above > 0 && tris.size() > params.binned_above) {
    BinnedWork top{root.box, std::move(root.ids), std::move(bounds)};
    build_binned(tris, params, top, 0, 1.0, *tree, [&builder](BinnedWork& w, int depth, double weight, TmpNode& out) {
      NodeWork node = to_events(w);
      TmpNode subtree;
      builder.build(node, depth, weight, subtree);
      compact_subtree(subtree, out);  // 8 bytes a node until the layout, instead of 40
    });
    return tree;
  }
  tbb::parallel_invoke([&] { events_of_bounds(bounds, 0, root.ev[0]); }, [&] { events_of_bounds(bounds, 1, root.ev[1]); },
                       [&] { events_of_bounds(bounds, 2, root.ev[2]); });
  std::vector<Box3f>().swap(bounds);
  builder.build(root, 0, 1.0, *tree);
  return tree;
}

}  // namespace kdt::builder
