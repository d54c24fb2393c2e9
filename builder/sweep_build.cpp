// Per node: sweep the three sorted event lists for the cheapest plane (SAH), classify the
// triangles, carry the events of one-sided triangles over in order, clip the straddling ones
// exactly to each child box and merge their new, sorted events in. Subtrees run in parallel.
#include "builder/sweep_build.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <bit>
#include <atomic>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "builder/binned_levels.h"
#include "builder/event_sweep.h"
#include "builder/events.h"
#include "builder/node_arena.h"
#include "builder/parts_build.h"
#include "builder/radix_sort.h"

namespace kdt::builder {
namespace {

// Sizes above which work is split between threads. They only decide how work is scheduled,
// never what is computed: every result is the same as the sequential one.
constexpr size_t kParallelAxes = 32768;
constexpr size_t kParallelClip = 4096;

constexpr uint8_t kBoth = 0, kLeft = 1, kRight = 2;  // where a triangle goes at a split

using EventList = LargeVector<uint64_t>;

struct NodeWork {
  Box3f box;
  LargeVector<uint32_t> ids;      // triangles of the node (indices into tris), ascending
  EventList ev[3];                // sorted events per axis, local indices into ids
};

class Builder {
 public:
  Builder(const MeshTriangles& tris, const SweepParams& params)
      : tris_(tris), params_(params) {}

  // Builds the subtree of W into OUT: a node of more than kSequentialSubtree references as a
  // TmpNode, its children in parallel; a smaller one as one compacted subtree.
  void build(NodeWork& w, int depth, double weight, TmpNode& out) {
    const uint32_t n = uint32_t(w.ids.size());
    if (n <= kSequentialSubtree) return build_compact(w, depth, weight, out);
    Split best;
    if (n > params_.max_leaf_size && depth < params_.max_depth) best = find_split(w);
    if (best.axis < 0 || !(best.cost < params_.cost.leaf(n))) {
      out.ref_count = n;
      out.refs = std::make_unique_for_overwrite<uint32_t[]>(n);
      std::copy(w.ids.begin(), w.ids.end(), out.refs.get());
      release(w);
      return report(weight);
    }
    NodeWork left, right;
    split_node(w, best, left, right);
    TmpNode* kids = make_inner(out, best.axis, best.pos);
    const double wl = share_below(weight, left.ids.size(), right.ids.size());
    tbb::parallel_invoke([&] { build(left, depth + 1, wl, kids[0]); },
                         [&] { build(right, depth + 1, weight - wl, kids[1]); });
  }

 private:
  // Subtrees of at most kSequentialSubtree references (those under the binned levels) are built
  // by one thread, depth first, straight into a compacted subtree in preorder
  // (builder/tmp_tree.h): no allocation a node, and nothing to compact after. Nothing in them
  // runs in parallel, so their thread's arrays can be reused from node to node (a thread that
  // waited in a parallel loop could run another subtree in the middle of its own).
  static constexpr uint32_t kSequentialSubtree = 16384;
  static_assert(kSequentialSubtree < kParallelAxes);

  static CompactSubtree& thread_preorder() {
    thread_local CompactSubtree preorder;
    return preorder;
  }
  static NodeArena& thread_arena() {
    thread_local NodeArena arena;
    return arena;
  }

  void build_compact(NodeWork& w, int depth, double weight, TmpNode& out) {
    CompactSubtree& preorder = thread_preorder();
    preorder.nodes.clear(), preorder.refs.clear();
    ArenaNode root;
    root.box = w.box;
    root.n = uint32_t(w.ids.size());
    root.ids = w.ids.data();
    for (int k = 0; k < 3; ++k) root.events[k] = uint32_t(w.ev[k].size()), root.ev[k] = w.ev[k].data();
    build_sequential(root, depth, preorder);
    release(w);
    auto compact = std::make_unique<CompactSubtree>();  // exactly sized: no slack held until the layout
    compact->nodes.assign(preorder.nodes.begin(), preorder.nodes.end());
    compact->refs.assign(preorder.refs.begin(), preorder.refs.end());
    out = TmpNode{};
    out.axis = 4;
    out.compact = std::move(compact);
    report(weight);  // once a subtree: a shared counter a leaf was a bottleneck of its own
  }

  // The preorder's nodes (CompactSubtree's words). An inner node is added before its children
  // and completed once the child below is: the child above starts where that one ends.
  static size_t add_inner(CompactSubtree& out) {
    out.nodes.push_back({});
    return out.nodes.size() - 1;
  }
  static void set_inner(CompactSubtree& out, size_t inner, int axis, float pos) {
    out.nodes[inner] = {compact_word(uint32_t(axis), out.nodes.size()), std::bit_cast<uint32_t>(pos)};
  }
  static void add_leaf(const uint32_t* ids, uint32_t n, CompactSubtree& out) {
    out.nodes.push_back({compact_word(3, n), uint32_t(out.refs.size())});
    out.refs.insert(out.refs.end(), ids, ids + n);
  }
  static void release(NodeWork& w) {
    LargeVector<uint32_t>().swap(w.ids);
    for (auto& e : w.ev) EventList().swap(e);
  }

  // A node of a sequential subtree, as NodeWork but with its arrays in the thread's arena (the
  // subtree's root: in its NodeWork).
  struct ArenaNode {
    Box3f box;
    uint32_t n = 0;
    const uint32_t* ids = nullptr;  // ascending
    uint32_t events[3] = {0, 0, 0};
    const uint64_t* ev[3] = {};     // sorted, as NodeWork::ev
  };

  // split_node's split by one thread, the children's arrays taken from the thread's arena and
  // given back once both children are built: most nodes are small, and there the lists'
  // allocations outweighed the node's own work.
  void build_sequential(const ArenaNode& w, int depth, CompactSubtree& out) {
    Split best;
    if (w.n > params_.max_leaf_size && depth < params_.max_depth && half_area(w.box) > 0)
      for (int k = 0; k < 3; ++k)  // one running best: ties go to the lower axis
        sweep_events(w.box, k, w.ev[k], w.events[k], w.n, params_.cost, best);
    if (best.axis < 0 || !(best.cost < params_.cost.leaf(w.n))) return add_leaf(w.ids, w.n, out);

    const int k = best.axis;
    const float p = best.pos;
    ArenaNode left, right;
    left.box = right.box = w.box;
    left.box.hi[k] = p;
    right.box.lo[k] = p;
    // The thread's scratch serves this split alone: it is done with before the children start.
    SplitScratch& scratch = thread_scratch();
    if (scratch.side.size() < w.n) {
      scratch.side.resize(w.n), scratch.pieces.resize(w.n);
      scratch.index[0].resize(w.n), scratch.index[1].resize(w.n);
    }
    uint8_t* side = scratch.side.data();
    std::fill(side, side + w.n, kBoth);
    classify(w.ev[k], w.events[k], best, side);
    // Straddlers clipped to each side, kept where they reach off the plane; child indices.
    std::array<Box3f, 2>* clipped = scratch.pieces.data();
    uint32_t* const index[2] = {scratch.index[0].data(), scratch.index[1].data()};
    bool straddlers = false;
    for (uint32_t l = 0; l < w.n; ++l) {
      if (side[l] == kBoth) {  // 4: a straddler, events of its own
        const Triangle t = tris_[w.ids[l]];
        side[l] = uint8_t(4 | straddler_pieces(t[0], t[1], t[2], left.box, right.box, k, p, clipped[l].data()));
        straddlers = true;
      }
      index[0][l] = left.n, index[1][l] = right.n;
      left.n += side[l] & 1;
      right.n += (side[l] >> 1) & 1;
    }
    NodeArena& arena = thread_arena();
    const NodeArena::Mark mark = arena.mark();
    uint32_t* ids[2] = {arena.take<uint32_t>(left.n), arena.take<uint32_t>(right.n)};
    for (uint32_t l = 0; l < w.n; ++l) {
      if (side[l] & 1) ids[0][index[0][l]] = w.ids[l];
      if (side[l] & 2) ids[1][index[1][l]] = w.ids[l];
    }
    left.ids = ids[0], right.ids = ids[1];
    const uint32_t* const renumber[2] = {index[0], index[1]};
    for (int axis = 0; axis < 3; ++axis) {
      EventList (&fresh)[2] = scratch.fresh;
      fresh[0].clear(), fresh[1].clear();
      for (uint32_t l = 0; straddlers && l < w.n; ++l) {
        if (!(side[l] & 4)) continue;
        if (side[l] & 1) add_events(clipped[l][0], axis, index[0][l], fresh[0]);
        if (side[l] & 2) add_events(clipped[l][1], axis, index[1][l], fresh[1]);
      }
      for (auto& f : fresh) std::sort(f.begin(), f.end());
      const uint64_t* fresh_of[2] = {fresh[0].data(), fresh[1].data()};
      const size_t fresh_n[2] = {fresh[0].size(), fresh[1].size()};
      // At most two events a reference, and the spare slot.
      uint64_t* out_of[2] = {arena.take<uint64_t>(2 * size_t(left.n) + 1), arena.take<uint64_t>(2 * size_t(right.n) + 1)};
      size_t count[2];
      carry_events(w.ev[axis], w.events[axis], side, renumber, fresh_of, fresh_n, out_of, count);
      left.events[axis] = uint32_t(count[0]), right.events[axis] = uint32_t(count[1]);
      left.ev[axis] = out_of[0], right.ev[axis] = out_of[1];
    }
    const size_t inner = add_inner(out);
    build_sequential(left, depth + 1, out);
    set_inner(out, inner, k, p);
    build_sequential(right, depth + 1, out);
    arena.release(mark);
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

  void sweep(const NodeWork& w, int k, Split& best) const {
    sweep_events(w.box, k, w.ev[k].data(), w.ev[k].size(), uint32_t(w.ids.size()), params_.cost, best);
  }

  // Classifies by the clipped bounds [lo, hi] on the split's axis (its M events EV; SIDE starts
  // kBoth), exactly as the sweep counted (Wald & Havran): hi <= p (ends at or before the plane)
  // left only, lo >= p (starts at or after it) right only, lo = hi = p (flat in the plane) the
  // side the sweep chose, lo < p < hi both. A triangle that only touches the plane from one side
  // stays on that side: rays crossing the plane visit both cells with closed intervals and find
  // it there. Written without branches on the event's type, which follows no pattern.
  static void classify(const uint64_t* ev, size_t m, const Split& s, uint8_t* side) {
    const uint32_t p_bits = order_bits(s.pos);
    const uint8_t planar_at_plane = s.planar_left ? kLeft : kRight;
    for (size_t i = 0; i < m; ++i) {
      const uint32_t l = event_local(ev[i]), pb = event_pos_bits(ev[i]);
      const EventType type = event_type(ev[i]);
      const uint8_t planar_side = pb < p_bits ? kLeft : pb > p_bits ? kRight : planar_at_plane;
      const uint8_t end_side = pb <= p_bits ? kLeft : side[l];
      const uint8_t start_side = pb >= p_bits ? kRight : side[l];
      side[l] = type == EventType::kEnd ? end_side : type == EventType::kStart ? start_side : planar_side;
    }
  }

  // One axis of a split: the children's event lists from the parent's M sorted events EV. The
  // events of one-sided triangles (SIDE kLeft or kRight) are kept in order, renumbered by
  // INDEX[c], and merged with each child's sorted events FRESH[c] (its straddlers' pieces).
  // OUT[c] has room for FRESH_N[c] + the events kept + 1; COUNT[c] receives the list's length.
  // Every event is written to both lists and kept where it belongs, with no branch on its side:
  // the kept ones land after room for the fresh ones, which are then merged forward (the write
  // position never passes the read position); the spare slot takes the last write.
  static void carry_events(const uint64_t* ev, size_t m, const uint8_t* side, const uint32_t* const index[2],
                           const uint64_t* const fresh[2], const size_t fresh_n[2], uint64_t* const out[2],
                           size_t count[2]) {
    size_t fill[2] = {fresh_n[0], fresh_n[1]};
    uint64_t* o0 = out[0];
    uint64_t* o1 = out[1];
    for (size_t i = 0; i < m; ++i) {
      const uint64_t e = ev[i];
      const uint32_t l = event_local(e);
      const uint8_t sd = side[l];
      o0[fill[0]] = with_local(e, index[0][l]);
      fill[0] += sd == kLeft;
      o1[fill[1]] = with_local(e, index[1][l]);
      fill[1] += sd == kRight;
    }
    for (int c = 0; c < 2; ++c) {
      uint64_t* o = out[c];
      const uint64_t* f = fresh[c];
      size_t i = fresh_n[c], j = 0, write = 0;
      while (j < fresh_n[c]) o[write++] = (i < fill[c] && o[i] < f[j]) ? o[i++] : f[j++];
      count[c] = fill[c];
    }
  }

  // The working arrays of one split: split_node's own, or a thread's in the sequential subtrees,
  // reused from node to node.
  struct SplitScratch {
    std::vector<uint8_t> side;
    std::vector<uint32_t> straddlers, index[2];
    std::vector<std::array<Box3f, 2>> pieces;  // below and above, per straddler (split_node) or reference
    std::vector<uint8_t> in_child;
    EventList fresh[2];
  };
  static SplitScratch& thread_scratch() {
    thread_local SplitScratch scratch;
    return scratch;
  }

  // The split of a node of more than kSequentialSubtree references, with loops in parallel.
  void split_node(NodeWork& w, const Split& s, NodeWork& left, NodeWork& right) {
    const uint32_t n = uint32_t(w.ids.size());
    SplitScratch scratch;
    const int k = s.axis;

    std::vector<uint8_t>& side = scratch.side;
    side.assign(n, kBoth);
    classify(w.ev[k].data(), w.ev[k].size(), s, side.data());

    left.box = right.box = w.box;
    left.box.hi[k] = s.pos;
    right.box.lo[k] = s.pos;

    // Clip the straddling triangles to both children. Their exact extent crosses the plane
    // (clip_bounds gives the exact float floor and ceiling, so lo < p < hi holds exactly), so
    // each side keeps a piece that reaches off the plane; a side whose piece came out empty or
    // flat in the plane would need no reference and is dropped, as Wald & Havran do.
    std::vector<uint32_t>& straddlers = scratch.straddlers;
    straddlers.clear();
    for (uint32_t l = 0; l < n; ++l)
      if (side[l] == kBoth) straddlers.push_back(l);
    const size_t ns = straddlers.size();
    std::vector<std::array<Box3f, 2>>& pieces = scratch.pieces;
    std::vector<uint8_t>& in_child = scratch.in_child;  // bit 0: left, bit 1: right
    pieces.resize(ns), in_child.resize(ns);
    const auto clip_range = [&](size_t begin, size_t end) {
      for (size_t j = begin; j < end; ++j) {
        const Triangle t = tris_[w.ids[straddlers[j]]];
        in_child[j] = uint8_t(straddler_pieces(t[0], t[1], t[2], left.box, right.box, k, s.pos, pieces[j].data()));
      }
    };
    if (ns >= kParallelClip)
      tbb::parallel_for(tbb::blocked_range<size_t>(0, ns, 512),
                        [&](const tbb::blocked_range<size_t>& r) { clip_range(r.begin(), r.end()); });
    else
      clip_range(0, ns);

    // Child indices, in the parent's order (so the carried-over events stay sorted). A
    // triangle's side becomes the children it goes to: bit 0 left, bit 1 right.
    constexpr uint32_t kNone = ~0u;
    std::vector<uint32_t>& left_index = scratch.index[0];
    std::vector<uint32_t>& right_index = scratch.index[1];
    left_index.resize(n), right_index.resize(n);
    uint32_t to_child[2] = {0, 0};
    for (uint32_t l = 0, j = 0; l < n; ++l) {
      if (side[l] == kBoth) side[l] = in_child[j++] | 4;  // 4: a straddler, events of its own
      const bool to_left = side[l] & 1, to_right = side[l] & 2;
      left_index[l] = to_left ? to_child[0]++ : kNone;
      right_index[l] = to_right ? to_child[1]++ : kNone;
    }
    left.ids.resize(to_child[0]);
    right.ids.resize(to_child[1]);
    for (uint32_t l = 0; l < n; ++l) {
      if (left_index[l] != kNone) left.ids[left_index[l]] = w.ids[l];
      if (right_index[l] != kNone) right.ids[right_index[l]] = w.ids[l];
    }

    const auto events_of_axis = [&](int axis, EventList (&fresh)[2]) {
      // New events of the clipped straddlers, sorted.
      fresh[0].clear(), fresh[1].clear();
      for (size_t j = 0; j < ns; ++j) {
        const uint32_t l = straddlers[j];
        if (in_child[j] & 1) add_events(pieces[j][0], axis, left_index[l], fresh[0]);
        if (in_child[j] & 2) add_events(pieces[j][1], axis, right_index[l], fresh[1]);
      }
      for (auto& f : fresh) std::sort(f.begin(), f.end());
      uint32_t kept[8] = {};
      for (uint64_t e : w.ev[axis]) ++kept[side[event_local(e)]];
      EventList* out[2] = {&left.ev[axis], &right.ev[axis]};
      const size_t fresh_n[2] = {fresh[0].size(), fresh[1].size()};
      out[0]->resize(fresh_n[0] + kept[kLeft] + 1);
      out[1]->resize(fresh_n[1] + kept[kRight] + 1);
      const uint32_t* indices[2] = {left_index.data(), right_index.data()};
      const uint64_t* fresh_of[2] = {fresh[0].data(), fresh[1].data()};
      uint64_t* out_of[2] = {out[0]->data(), out[1]->data()};
      size_t count[2];
      carry_events(w.ev[axis].data(), w.ev[axis].size(), side.data(), indices, fresh_of, fresh_n, out_of, count);
      out[0]->resize(count[0]), out[1]->resize(count[1]);
      EventList().swap(w.ev[axis]);
    };
    if (n >= kParallelAxes) {
      EventList fresh[3][2];
      tbb::parallel_invoke([&] { events_of_axis(0, fresh[0]); }, [&] { events_of_axis(1, fresh[1]); },
                           [&] { events_of_axis(2, fresh[2]); });
    } else {
      for (int axis = 0; axis < 3; ++axis) events_of_axis(axis, scratch.fresh);
    }
    LargeVector<uint32_t>().swap(w.ids);
  }

  static void add_events(const Box3f& b, int axis, uint32_t local, EventList& out) {
    uint64_t e[2];
    out.insert(out.end(), e, e + events_of(b.lo[axis], b.hi[axis], local, e));
  }

  const MeshTriangles& tris_;
  const SweepParams& params_;
  std::atomic<uint64_t> done_{0}, next_report_{0};
  std::mutex progress_mutex_;
};

// The sorted events of one axis of triangles with bounds BOUNDS (local index = position).
// Keys are unique, so any sort gives the same order.
void events_of_bounds(const LargeVector<Box3f>& bounds, int axis, EventList& ev) {
  ev.resize(2 * bounds.size());
  size_t m = 0;
  for (uint32_t t = 0; t < uint32_t(bounds.size()); ++t) m += size_t(events_of(bounds[t].lo[axis], bounds[t].hi[axis], t, ev.data() + m));
  ev.resize(m);
  // The binned levels' subtrees (by the thousand, one thread each) by radix; the root of a build
  // without binned levels by TBB's parallel sort.
  constexpr size_t kParallelSort = size_t(1) << 20;
  thread_local std::vector<uint64_t> scratch;
  if (ev.size() > kParallelSort) tbb::parallel_sort(ev.begin(), ev.end());
  else radix_sort(ev.data(), ev.size(), scratch);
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
  LargeVector<Box3f>().swap(w.bounds);
  return node;
}

}  // namespace

std::unique_ptr<TmpNode> sweep_build(const MeshTriangles& tris, const Box3f& root_box,
                                     const SweepParams& params, PartsReport* parts) {
  if (tris.size() > kMaxLocalIndex) throw std::length_error("kdbuild: too many triangles");
  Builder builder(tris, params);
  const ExactSubtree exact = [&builder](BinnedWork& w, int depth, double weight, TmpNode& out) {
    NodeWork node = to_events(w);
    builder.build(node, depth, weight, out);
  };
  auto tree = std::make_unique<TmpNode>();
  if (params.part_refs > 0 && params.binned_above > 0 && tris.size() > params.part_refs &&
      tris.size() > params.binned_above) {
    const PartsReport report = build_in_parts(tris, root_box, params, *tree, exact);
    if (parts) *parts = report;
    return tree;
  }
  NodeWork root;
  root.box = root_box;
  root.ids.resize(tris.size());
  for (uint32_t t = 0; t < uint32_t(tris.size()); ++t) root.ids[t] = t;
  // Root events: the triangles' bounds inside the root box (their vertex bounds when the box
  // contains them), sorted once per axis. Keys are unique, so any sort gives the same order.
  LargeVector<Box3f> bounds(tris.size());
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
  if (params.binned_above > 0 && tris.size() > params.binned_above) {
    BinnedWork top{root.box, std::move(root.ids), std::move(bounds)};
    build_binned(tris, params, top, 0, 1.0, *tree, exact);
    return tree;
  }
  tbb::parallel_invoke([&] { events_of_bounds(bounds, 0, root.ev[0]); }, [&] { events_of_bounds(bounds, 1, root.ev[1]); },
                       [&] { events_of_bounds(bounds, 2, root.ev[2]); });
  LargeVector<Box3f>().swap(bounds);
  builder.build(root, 0, 1.0, *tree);
  return tree;
}

}  // namespace kdt::builder
