// Ray/triangle test on the file's Plücker edge records (format::TriangleRecord).
//
// The ray's line is formed once, in the records' frame (origin translated by -frame_origin, both
// scaled by TreeRef::record_unit, a power of two: exact, so t is unchanged). For
// each triangle, the permuted inner product of the ray with edge i, s_i = d_ray . m_i + d_i . m_ray,
// has the sign of the side of edge i the ray passes on. The ray crosses the triangle when all
// three signs agree (two-sided), up to a tiny slack (see kEdgeSlack). Shared edges are stored
// bit-identical up to sign, so the two triangles of an edge get exactly opposite products and a
// ray through the edge is accepted by at least one of them: no leaks.
// s_i is proportional to the area of the sub-triangle (hit, v_i, v_(i+1)), i.e. to the weight of
// the opposite vertex v_(i+2): u (weight of v1) = s2 / sum, v (weight of v2) = s0 / sum.
// The distance follows from the plane: t = n . (v0 - o') / n . d.
#pragma once

#include "format/layout.h"
#include "tracer/core/hd.h"
#include "tracer/core/intersection.h"
#include "tracer/core/ray_setup.h"
#include "tracer/core/tree_ref.h"

namespace kdt::tracer {

class PluckerIntersector {
 public:
  KDT_HD PluckerIntersector(const TreeRef& tree, const PreparedRay& ray)
      : o_(tree.record_unit * (make_vec3(ray.o) - make_vec3(tree.frame_origin))),
        d_(tree.record_unit * make_vec3(ray.d)),
        m_(cross(o_, d_)) {}

  // The line as of_line takes it: o - frame_origin and d in the records' unit, then the moment.
  KDT_HD void line(float* out) const {
    const Vec3 parts[3] = {o_, d_, m_};
    for (int i = 0; i < 3; ++i) {
      out[3 * i] = parts[i].x;
      out[3 * i + 1] = parts[i].y;
      out[3 * i + 2] = parts[i].z;
    }
  }

  // False for a ray whose line is too large for the test's products (which would overflow into
  // false hits): such rays are traced as misses. Records are at most about 1 in size.
  KDT_HD bool usable() const { return line_fits(&d_.x) && line_fits(&m_.x); }
  static constexpr float kMaxLine = 1.329228e36f;  // 2^120
  KDT_HD static bool line_fits(const float* v) {
    return abs_f(v[0]) <= kMaxLine && abs_f(v[1]) <= kMaxLine && abs_f(v[2]) <= kMaxLine;
  }

  // The intersector of a ray whose line (o - frame_origin, d, moment: 9 floats) was formed
  // elsewhere with the same operations (the CPU lane kernels' vector set-up).
  KDT_HD static PluckerIntersector of_line(const float* line) {
    PluckerIntersector p;
    p.o_ = make_vec3(line);
    p.d_ = make_vec3(line + 3);
    p.m_ = make_vec3(line + 6);
    return p;
  }

  // Accepts a crossing at t in [tmin, tmax] (inclusive) and fills HIT (record left to the caller).
  KDT_HD bool intersect(const format::TriangleRecord& tri, uint32_t /*record*/, float tmin, float tmax,
                        Candidate& hit) const {
    float s[3];
    sides(tri, s);
    const float s0 = s[0], s1 = s[1], s2 = s[2];
    // The three products sum to d . n (the moments of a closed loop add up to the normal), so
    // s_i / sum are the barycentric coordinates. Accepting those >= -kEdgeSlack closes the
    // pinholes that float rounding of the records opens at vertices (shared edges alone are closed
    // exactly by the opposite products); it widens each triangle by a few ulps of its size.
    // One branch on the combined test: the side and sign tests themselves are unpredictable (most
    // tests reject), and evaluated without branches they cost less than their mispredictions.
    // sum == 0 (ray in the triangle's plane, degenerate triangle) and NaN fail both sign tests.
    const float sum = s0 + s1 + s2;
    const float slack = kEdgeSlack * abs_f(sum);
    const bool front = (sum > 0.0f) & (s0 >= -slack) & (s1 >= -slack) & (s2 >= -slack);
    const bool back = (sum < 0.0f) & (s0 <= slack) & (s1 <= slack) & (s2 <= slack);
    if (!(front | back)) return false;
    const Vec3 n = make_vec3(tri.normal);
    const float den = dot(n, d_);
    if (den == 0.0f) return false;
    const float t = dot(n, make_vec3(tri.v0) - o_) / den;
    if (!(t >= tmin && t <= tmax)) return false;  // NaN fails here too
    const float inv_sum = 1.0f / sum;
    hit.t = t;
    hit.u = s2 * inv_sum;
    hit.v = s0 * inv_sum;
    return true;
  }

  // Barycentric slack of the inside test (2^-17, about 7.6e-6).
  static constexpr float kEdgeSlack = 7.62939453125e-06f;

  // The three permuted inner products, edge by edge.
  KDT_HD void sides(const format::TriangleRecord& tri, float* s) const {
    s[0] = side(tri.edge[0]);
    s[1] = side(tri.edge[1]);
    s[2] = side(tri.edge[2]);
  }

  KDT_HD const Vec3& origin() const { return o_; }  // the line's, in the records' frame and unit
  KDT_HD const Vec3& direction() const { return d_; }

 private:
  PluckerIntersector() = default;
  // Permuted inner product of the ray line (d_, m_) with the edge line (e[0..2], e[3..5]).
  KDT_HD float side(const float* e) const {
    return (d_.x * e[3] + d_.y * e[4] + d_.z * e[5]) + (e[0] * m_.x + e[1] * m_.y + e[2] * m_.z);
  }

  Vec3 o_;  // origin relative to the frame origin
  Vec3 d_;
  Vec3 m_;  // moment o_ x d_
};

}  // namespace kdt::tracer
