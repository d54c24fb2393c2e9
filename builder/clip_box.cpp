// Sutherland–Hodgman clipping of a triangle against the six planes of a box, first in interval
// arithmetic (CGAL::Interval_nt under upward rounding), and, when an interval comparison or the
// final rounding to float is uncertain, again with exact rationals: CGAL's filtered-exact pattern.
#include "builder/clip_box.h"

#include <CGAL/Exact_rational.h>
#include <CGAL/FPU.h>
#include <CGAL/Interval_nt.h>
#include <CGAL/Uncertain.h>

#include <cmath>
#include <limits>
#include <utility>

namespace kdt::builder {
namespace {

constexpr int kMaxVertices = 12;  // a triangle clipped by 6 planes has at most 9 vertices

template <class FT>
struct Point {
  FT x[3];
};

bool on_plane(const CGAL::Interval_nt<false>& x, const CGAL::Interval_nt<false>& c) {
  return x.is_point() && c.is_point() && x.inf() == c.inf();
}
bool on_plane(const CGAL::Exact_rational& x, const CGAL::Exact_rational& c) { return x == c; }

// The working values of one clip: the polygon before and after a plane, the plane, and the terms
// of an edge's crossing. The exact pass keeps a thread's from call to call, so that the rationals'
// digits reuse their memory: allocating it was most of that pass's cost.
template <class FT>
struct ClipScratch {
  Point<FT> poly[2][kMaxVertices];
  FT plane, t, d, term;
};

// Keeps the part of polygon IN (N vertices) with coordinate AXIS >= C (ABOVE) or <= C, in OUT.
// Comparisons with Interval_nt throw Uncertain_conversion_exception when undecidable.
template <class FT>
int clip_plane(const Point<FT>* in, int n, Point<FT>* out, int axis, const FT& c, bool above, ClipScratch<FT>& s) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const Point<FT>& p = in[i];
    const Point<FT>& q = in[i + 1 == n ? 0 : i + 1];
    const bool p_in = above ? bool(p.x[axis] >= c) : bool(p.x[axis] <= c);
    const bool q_in = above ? bool(q.x[axis] >= c) : bool(q.x[axis] <= c);
    if (p_in) out[m++] = p;
    // One end strictly outside: the edge crosses the plane, unless the inside end lies on it
    // (then the crossing is that end, kept on its own; computing it again would only blur it).
    if (p_in != q_in && !on_plane((p_in ? p : q).x[axis], c)) {
      // t = (c - p) / (q - p), then r = p + (q - p) t per coordinate, in place.
      s.t = c, s.t -= p.x[axis];
      s.d = q.x[axis], s.d -= p.x[axis];
      s.t /= s.d;
      Point<FT>& r = out[m++];
      for (int k = 0; k < 3; ++k) {
        if (k == axis) {
          r.x[k] = c;
          continue;
        }
        s.term = q.x[k], s.term -= p.x[k], s.term *= s.t;
        r.x[k] = p.x[k], r.x[k] += s.term;
      }
    }
  }
  return m;
}

// Clips with the planes that cut the triangle (CUT: bit 2k = lower plane of axis k, 2k+1 upper).
// Returns the vertex count; the vertices are in POLY (one of S's polygons).
template <class FT>
int clip_polygon(const Vec3f* v, const Box3f& box, unsigned cut, ClipScratch<FT>& s, const Point<FT>*& poly) {
  Point<FT>* now = s.poly[0];
  Point<FT>* next = s.poly[1];
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) now[i].x[k] = double(v[i][k]);
  int n = 3;
  for (int k = 0; k < 3 && n > 0; ++k) {
    if (cut & (1u << (2 * k))) {
      s.plane = double(box.lo[k]);
      n = clip_plane(now, n, next, k, s.plane, true, s);
      std::swap(now, next);
    }
    if (n > 0 && (cut & (2u << (2 * k)))) {
      s.plane = double(box.hi[k]);
      n = clip_plane(now, n, next, k, s.plane, false, s);
      std::swap(now, next);
    }
  }
  poly = now;
  return n;
}

// Largest float <= d and smallest float >= d (correct under any rounding mode).
float float_down(double d) {
  float f = float(d);
  if (double(f) > d) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
float float_up(double d) {
  float f = float(d);
  if (double(f) < d) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

enum class IntervalClip { kEmpty, kBounds, kUndecided };

// Interval pass. kUndecided when the intervals around the exact minimum (maximum) do not round to
// one float: the exact pass then gives the exact float floor (ceiling). That happens almost only
// when the exact value is itself a float (on refined meshes, a vertex of coplanar neighbours that
// two split planes pass through), which is exactly when a bound one ulp off would change the
// classification. It is told by a return value, not an exception, because it is common (2% of
// the clips on the dragon cut 2 x 2, where unwinding the exception cost 2-3% of the build). A
// side test that cannot be decided still throws Uncertain_conversion_exception (rare).
IntervalClip clip_interval(const Vec3f* v, const Box3f& box, unsigned cut, Box3f& out) {
  using I = CGAL::Interval_nt<false>;
  double min_inf[3], min_sup[3], max_inf[3], max_sup[3];
  {
    CGAL::Protect_FPU_rounding<true> rounding_upward;
    ClipScratch<I> scratch;
    const Point<I>* poly = nullptr;
    const int n = clip_polygon<I>(v, box, cut, scratch, poly);
    if (n == 0) return IntervalClip::kEmpty;
    for (int k = 0; k < 3; ++k) {
      min_inf[k] = min_sup[k] = std::numeric_limits<double>::infinity();
      max_inf[k] = max_sup[k] = -std::numeric_limits<double>::infinity();
      for (int i = 0; i < n; ++i) {
        const I& x = poly[i].x[k];
        min_inf[k] = std::min(min_inf[k], x.inf());
        min_sup[k] = std::min(min_sup[k], x.sup());
        max_inf[k] = std::max(max_inf[k], x.inf());
        max_sup[k] = std::max(max_sup[k], x.sup());
      }
    }
  }
  // The exact minimum lies in [min_inf, min_sup], the maximum in [max_inf, max_sup].
  for (int k = 0; k < 3; ++k) {
    out.lo[k] = float_down(min_inf[k]);
    out.hi[k] = float_up(max_sup[k]);
    if (out.lo[k] != float_down(min_sup[k]) || out.hi[k] != float_up(max_inf[k])) return IntervalClip::kUndecided;
  }
  return IntervalClip::kBounds;
}

bool clip_exact(const Vec3f* v, const Box3f& box, unsigned cut, Box3f& out) {
  using Q = CGAL::Exact_rational;
  thread_local ClipScratch<Q> scratch;
  const Point<Q>* poly = nullptr;
  const int n = clip_polygon<Q>(v, box, cut, scratch, poly);
  if (n == 0) return false;
  for (int k = 0; k < 3; ++k) {
    int lo = 0, hi = 0;  // the vertices of the least and the greatest coordinate
    for (int i = 1; i < n; ++i) {
      if (poly[i].x[k] < poly[lo].x[k]) lo = i;
      if (poly[i].x[k] > poly[hi].x[k]) hi = i;
    }
    // to_interval gives adjacent (or equal) doubles around the value; floats are doubles, so
    // rounding the lower end down (the upper end up) gives the exact float floor (ceiling).
    out.lo[k] = float_down(CGAL::to_interval(poly[lo].x[k]).first);
    out.hi[k] = float_up(CGAL::to_interval(poly[hi].x[k]).second);
  }
  return true;
}

}  // namespace

ClipCounters& clip_counters() {
  thread_local ClipCounters counters;
  return counters;
}

bool clip_bounds(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Box3f& box, Box3f& out) {
  const Vec3f v[3] = {a, b, c};
  // Exact float tests on the input vertices: which planes cut the triangle at all.
  unsigned cut = 0;
  for (int k = 0; k < 3; ++k) {
    const float lo = std::min({a[k], b[k], c[k]}), hi = std::max({a[k], b[k], c[k]});
    if (hi < box.lo[k] || lo > box.hi[k]) return false;  // wholly outside one slab
    if (lo < box.lo[k]) cut |= 1u << (2 * k);
    if (hi > box.hi[k]) cut |= 2u << (2 * k);
    out.lo[k] = lo;
    out.hi[k] = hi;
  }
  if (cut == 0) return true;  // wholly inside: the vertex bounds are exact
  ClipCounters& counters = clip_counters();
  ++counters.calls;
  IntervalClip clipped;
  try {
    clipped = clip_interval(v, box, cut, out);
  } catch (const CGAL::Uncertain_conversion_exception&) {
    clipped = IntervalClip::kUndecided;
  }
  bool nonempty = clipped == IntervalClip::kBounds;
  if (clipped == IntervalClip::kUndecided) {
    ++counters.exact_fallbacks;
    nonempty = clip_exact(v, box, cut, out);
  }
  if (!nonempty) return false;
  for (int k = 0; k < 3; ++k) {  // already inside in exact terms; keeps the invariant explicit
    out.lo[k] = std::max(out.lo[k], box.lo[k]);
    out.hi[k] = std::min(out.hi[k], box.hi[k]);
  }
  return true;
}

}  // namespace kdt::builder
