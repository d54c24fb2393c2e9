// The robust mode's ray/triangle test (spec/ROBUST.md): the fast mode's Plücker products on the
// float records, trusted only where they are provably right, else the exact decision on the
// mesh's own floats (exact/predicates.h). So the answers are exact, and the exact path is rare.
//
// The filter. A side product s = d'.m + e.m' (plucker.h) computed in float from the rounded
// records differs from the exact S (spec/ROBUST.md, in the records' frame and unit) by at most
//   u (|d'| . M_bar) + u (|m| . |e|) + 3.1 u (|e| . m_bar) + gamma_6 (|d'| . |m| + |e| . |m'|)
// where u = 2^-24, M_bar bounds the rounding of the edge's moment (its 1-norm plus its double
// evaluation's error: builder/robust_records.cpp), m_bar_i = |o'_j d'_k| + |o'_k d'_j| bounds the
// ray moment's, and the record's edge is within u of the exact one. All of it is below
//   kSideError (|d'|_inf moment_bound + m_max edge_bound),   kSideError = 24 u,
// with m_max = max_i m_bar_i (+ the far-origin move's rounding, below). A sign is trusted when
// |s| exceeds that bound. The distance t = n.(v0 - o') / n.d' gets an interval in the same way:
// numerator and denominator are each within kDistanceError sum_i (|n_i| + 2^-28 E^2)(...) of the
// exact ones (E = edge_bound bounds the edges, so 2^-28 E^2 covers the normal's double rounding),
// and |t - t_exact| <= (num_err + |t| den_err) / (|den| - den_err).
// A far origin (far_origin.h) moved onto the line and rounded to float is off the exact line by at
// most u |o_moved| per component: that term joins m_max and the numerator's error; the exact
// decisions always use the ray as given.
#pragma once

#include <cstdint>

#include "format/layout.h"
#include "tracer/core/exact/predicates.h"
#include "tracer/core/hd.h"
#include "tracer/core/intersection.h"
#include "tracer/core/loads.h"
#include "tracer/core/plucker.h"
#include "tracer/core/ray.h"
#include "tracer/core/ray_setup.h"
#include "tracer/core/tree_ref.h"
#include "tracer/core/vec.h"

namespace kdt::tracer {

inline constexpr float kUnitRoundoff = 5.9604644775390625e-08f;  // 2^-24
inline constexpr float kSideError = 24.0f * kUnitRoundoff;
inline constexpr float kDistanceError = 24.0f * kUnitRoundoff;
inline constexpr float kThinNormal = 0x1p-28f;  // the normal's double rounding, relative to edge_bound^2

// The filter's terms of one ray (see above): the origin's and the direction's bounds in the
// records' frame and unit.
struct RobustRayTerms {
  float o_err[3];  // |o_i| (+ the moved origin's rounding)
  float d_max;     // |d'|_inf
  float m_max;     // max_i (o_err_j |d_k| + o_err_k |d_j|)
};

// kDeferExact: wherever the float filter cannot decide, give up on the ray instead of deciding
// exactly: intersect() then returns a hit whose t_error is a NaN, on which the queries of
// robust_queries.h stop (and where two hits' intervals overlap, they give up themselves). The
// GPU's first pass (tracer/cuda/trace_kernel.cu) traces with it, and traces the rays that gave up
// again with the exact decisions: every decision it does take is the exact mode's own (the same
// float operations), so the other rays' hits are the exact mode's bit for bit, while the kernel
// every ray runs holds no exact code.
template <bool kDeferExact>
class BasicRobustIntersector {
 public:
  static constexpr bool kDefersExact = kDeferExact;

  // RAY as given; PREPARED its set-up, its origin possibly moved by MOVED (far_origin.h).
  KDT_HD BasicRobustIntersector(const TreeRef& tree, const PreparedRay& prepared, const Ray& ray, double moved)
      : BasicRobustIntersector(tree, PluckerIntersector(tree, prepared), prepared.o, ray, moved) {}

  // The same from the ray's Plücker line FAST, formed elsewhere from the (moved) origin ORIGIN.
  KDT_HD BasicRobustIntersector(const TreeRef& tree, const PluckerIntersector& fast, const float* origin,
                                const Ray& ray, double moved)
      : BasicRobustIntersector(tree, fast, ray, moved, ray_terms(tree, fast, origin, moved)) {}

  // The same with the filter's ray terms TERMS made elsewhere (the lane kernels make them 8 rays
  // at a time, by ray_terms' float steps).
  KDT_HD BasicRobustIntersector(const TreeRef& tree, const PluckerIntersector& fast, const Ray& ray, double moved,
                                const RobustRayTerms& terms)
      : fast_(fast),
        o_{ray.o[0], ray.o[1], ray.o[2]},
        d_{ray.d[0], ray.d[1], ray.d[2]},
        tmin_(ray.tmin),
        tmax_(ray.tmax),
        moved_(moved),
        robust_(tree.robust),
        vertices_(tree.vertices),
        face_ids_(tree.face_ids),
        d_max_(terms.d_max),
        m_max_(terms.m_max),
        o_err_{terms.o_err[0], terms.o_err[1], terms.o_err[2]} {}

  // The filter's ray terms of the line FAST, from the (moved) origin ORIGIN.
  KDT_HD static RobustRayTerms ray_terms(const TreeRef& tree, const PluckerIntersector& fast, const float* origin,
                                         double moved) {
    const Vec3 o = fast.origin(), d = fast.direction();
    // The moved origin's rounding, in the records' unit (0 for an origin as given).
    const float move_error = moved == 0.0 ? 0.0f
                                          : kUnitRoundoff * tree.record_unit *
                                                max_f(max_f(abs_f(origin[0]), abs_f(origin[1])), abs_f(origin[2]));
    const float oe[3] = {abs_f(o.x) + move_error, abs_f(o.y) + move_error, abs_f(o.z) + move_error};
    const float de[3] = {abs_f(d.x), abs_f(d.y), abs_f(d.z)};
    RobustRayTerms terms;
    terms.d_max = max_f(max_f(de[0], de[1]), de[2]);
    terms.m_max = 0.0f;
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, k = (i + 2) % 3;
      terms.m_max = max_f(terms.m_max, oe[j] * de[k] + oe[k] * de[j]);
    }
    for (int i = 0; i < 3; ++i) terms.o_err[i] = oe[i];
    return terms;
  }

  KDT_HD bool usable() const { return fast_.usable() && robust_ != nullptr; }

  // Fills HIT when the exact line crosses triangle RECORD at an exact distance inside the ray's
  // own [tmin, tmax] and, as far as the float interval tells, not beyond QMAX (the query's best so
  // far, in the moved frame; ties are left to the query). HIT.t is in the moved frame, with its
  // error bound in HIT.t_error.
  KDT_HD bool intersect(const format::TriangleRecord& tri, uint32_t record, float /*qmin*/, float qmax,
                        Candidate& hit) const {
    float s[3];
    fast_.sides(tri, s);
    const format::RobustRecord rr = robust_[record];
    const float bound = kSideError * (d_max_ * rr.moment_bound + m_max_ * rr.edge_bound);
    const bool pos0 = s[0] > bound, pos1 = s[1] > bound, pos2 = s[2] > bound;
    const bool neg0 = s[0] < -bound, neg1 = s[1] < -bound, neg2 = s[2] < -bound;
    if ((pos0 | pos1 | pos2) & (neg0 | neg1 | neg2)) return false;  // the usual case: certainly outside
    const bool certain = (pos0 & pos1 & pos2) | (neg0 & neg1 & neg2);
    if (!certain) {
      if constexpr (kDeferExact) return give_up(hit);
      if (!exactly_inside(record)) return false;
    }
    float t, err;
    float_distance(tri, rr.edge_bound, t, err);
    return crossing(record, t, err, s, qmax, hit);
  }

  // The rest of intersect() for a triangle that the line crosses, given the float distance T and
  // its bound ERR of float_distance() (ERR infinite: grazing) and the side products S: the
  // distance against the ray's interval, then against QMAX, and the hit's barycentrics. The lane
  // kernels call it with the values they computed in vectors by the same operations.
  KDT_HD bool crossing(uint32_t record, float t, float err, const float* s, float qmax, Candidate& hit) const {
    const Decision within = within_ray(record, t, err);
    if (within != Decision::kYes) return within == Decision::kUndecided ? give_up(hit) : false;
    hit.record = record;
    hit.t = t;
    hit.t_error = err;
    if (hit.t - hit.t_error > qmax) return false;  // certainly beyond the best so far
    const float sum = s[0] + s[1] + s[2];
    const float inv_sum = sum != 0.0f ? 1.0f / sum : 0.0f;
    hit.u = clamp01(s[2] * inv_sum);
    hit.v = clamp01(s[0] * inv_sum);
    return true;
  }

  // The exact triangle of RECORD (its world floats).
  KDT_HD exact::Triangle triangle(uint32_t record) const {
    const format::RobustRecord rr = robust_[record];
    exact::Triangle t;
    exact::P3* v[3] = {&t.v0, &t.v1, &t.v2};
    for (int i = 0; i < 3; ++i) {
      const float* p = vertices_ + 3 * size_t(rr.vertex[i]);
      *v[i] = exact::P3{p[0], p[1], p[2]};
    }
    return t;
  }

  // The sign of t_a - t_b, exactly, for two crossed triangles (never called when deferring).
  KDT_HD int compare(uint32_t record_a, uint32_t record_b) const {
    static_assert(!kDeferExact, "a query that defers exact decisions gives up instead of comparing");
    return exact::compare_distances(triangle(record_a), triangle(record_b), o_, d_);
  }

  // Whether HIT is the mark of giving up on the ray (kDeferExact).
  KDT_HD static bool gave_up(const Candidate& hit) { return kDeferExact && hit.t_error != hit.t_error; }

  KDT_HD uint32_t face_id(uint32_t record) const { return face_ids_ ? face_ids_[record] : record; }
  // The filter's ray terms (the lane kernels' 8-wide filter repeats its float steps).
  KDT_HD float direction_max() const { return d_max_; }
  KDT_HD float moment_max() const { return m_max_; }
  KDT_HD const float* origin_error() const { return o_err_; }
  KDT_HD double moved() const { return moved_; }

 private:
  KDT_HD static float clamp01(float x) { return x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x); }

  enum class Decision { kNo, kYes, kUndecided };  // kUndecided: only when deferring

  // The mark of giving up (see above): a hit whose t_error is a NaN.
  KDT_HD static bool give_up(Candidate& hit) {
    hit.t = 0.0f;
    hit.t_error = __builtin_nanf("");
    hit.u = hit.v = 0.0f;
    return true;
  }

  KDT_HD bool exactly_inside(uint32_t record) const { return exact::line_crosses(triangle(record), o_, d_); }

  // The distance T of the line to TRI's plane (moved frame) in float and a bound ERR on its error;
  // ERR infinite where the line grazes the plane (the float distance says nothing there).
  KDT_HD void float_distance(const format::TriangleRecord& tri, float edge_bound, float& t, float& err) const {
    const Vec3 n = make_vec3(tri.normal), o = fast_.origin(), d = fast_.direction();
    const float thin = kThinNormal * edge_bound * edge_bound;
    const float na[3] = {abs_f(n.x) + thin, abs_f(n.y) + thin, abs_f(n.z) + thin};
    const float num = dot(n, make_vec3(tri.v0) - o), den = dot(n, d);
    const float num_err = kDistanceError * (na[0] * (abs_f(tri.v0[0]) + o_err_[0]) + na[1] * (abs_f(tri.v0[1]) + o_err_[1]) +
                                            na[2] * (abs_f(tri.v0[2]) + o_err_[2]));
    const float den_err = kDistanceError * (na[0] * abs_f(d.x) + na[1] * abs_f(d.y) + na[2] * abs_f(d.z));
    if (abs_f(den) > 2.0f * den_err) {
      t = num / den;
      err = (num_err + abs_f(t) * den_err) / (abs_f(den) - den_err) * (1.0f + 8.0f * kUnitRoundoff) +
            kUnitRoundoff * abs_f(t);
    } else {
      t = 0.0f;
      err = kInfinity;
    }
  }

  // Whether the exact distance of the line's crossing of RECORD lies in the ray's own [tmin, tmax],
  // from the float interval T +- ERR where it decides, else exactly (or undecided, when
  // deferring). A grazing crossing (ERR infinite) then gets its distance estimated in double.
  KDT_HD Decision within_ray(uint32_t record, float& t, float& err) const {
    const double lo = double(t) - double(err) + moved_, hi = double(t) + double(err) + moved_;
    const bool surely_above = lo >= double(tmin_), surely_below = hi <= double(tmax_);
    if (hi < double(tmin_) || lo > double(tmax_)) return Decision::kNo;
    if constexpr (kDeferExact) {
      if (!surely_above || !surely_below || !(err < kInfinity)) return Decision::kUndecided;
    } else {
      if (!surely_above && exact::compare_distance(triangle(record), o_, d_, tmin_) < 0) return Decision::kNo;
      if (!surely_below && exact::compare_distance(triangle(record), o_, d_, tmax_) > 0) return Decision::kNo;
      if (!(err < kInfinity)) {  // grazing: the exact distance, estimated in double
        t = float(exact::estimate_distance(triangle(record), o_, d_) - moved_);
        err = kUnitRoundoff * 4.0f * abs_f(t) + float(1e-30);
      }
    }
    return Decision::kYes;
  }

  PluckerIntersector fast_;
  exact::P3 o_, d_;
  float tmin_, tmax_;
  double moved_;
  const format::RobustRecord* robust_;
  const float* vertices_;
  const uint32_t* face_ids_;
  float d_max_, m_max_;
  float o_err_[3];
};

// The robust mode's intersector: exact decisions where the filter cannot decide.
using RobustIntersector = BasicRobustIntersector<false>;
// The GPU's first pass: the filter's decisions only (see above).
using FilterOnlyIntersector = BasicRobustIntersector<true>;

}  // namespace kdt::tracer
