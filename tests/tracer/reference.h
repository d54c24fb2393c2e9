// Independent reference for the tracer tests: brute force over every triangle of the soup (not the
// tree, not the Plücker records), Möller-Trumbore in double precision on the float inputs.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "builder/triangle_soup.h"
#include "tracer/core/ray.h"

namespace kdt::test {

struct RefHit {
  double t;
  uint32_t prim;
  double u, v;
  double margin;  // min(u, v, 1 - u - v): how far inside the triangle (barycentric units)
  double cosine;  // |cos| of the angle between the ray and the triangle's normal
};

// Every crossing of a ray's line with a triangle at any t (margin down to -1e-4, so that near
// misses are seen too), sorted by t.
class ReferenceTracer {
 public:
  explicit ReferenceTracer(const builder::TriangleSoup& soup);
  std::vector<RefHit> hits(const tracer::Ray& ray) const;
  // How far the point of triangle PRIM moves when its barycentrics (u, v) change by (DU, DV).
  double barycentric_shift(uint32_t prim, double du, double dv) const;

 private:
  using V = std::array<double, 3>;
  struct Tri {
    V v0, e1, e2;
  };
  std::vector<Tri> tris_;
};

// Tolerances of the comparison (stated in the tests' report):
//  - a reference hit whose margin is below kGrazeMargin passes within float rounding of an edge:
//    the tracer may take it or not;
//  - distances: |t - t_ref| <= kDistanceTol * (t_ref + D / |d|) / max(cos, 1e-3), D the scene
//    diagonal, cos the angle between ray and triangle normal (the plane distance of a float test
//    loses precision as 1/cos); the same bound decides whether two candidates are "tied".
inline constexpr double kGrazeMargin = 3e-5;
inline constexpr double kDistanceTol = 1e-5;
//  - the hit point the barycentrics give, v0 + u e1 + v e2: off the reference's by at most
//    kPositionTol * (t_ref |d| + D) / max(cos, 1e-3). Measured in space rather than in (u, v),
//    which on a long thin triangle magnifies a tiny shift along its short side.
inline constexpr double kPositionTol = 1e-5;

struct Agreement {
  size_t rays = 0;
  size_t hits = 0;            // rays the reference hits (solidly, in range)
  size_t clear = 0;           // rays with no reference hit within kGrazeMargin of an edge
  size_t same_answer = 0;     // same primitive (or both miss) as the reference's nearest
  size_t ties = 0;            // of those: another triangle at exactly the same distance
  size_t tolerated = 0;       // different, but within the tolerances above
  size_t failures = 0;
  size_t clear_same = 0;      // of the clear rays: same answer
  double max_distance_error = 0;  // max |t - t_ref| * cos / (t_ref + D/|d|) over hits
  double max_position_error = 0;  // max |p(u, v) - p(u_ref, v_ref)| cos / (t_ref |d| + D) over hits
  std::vector<std::string> examples;  // the first failures, described
  std::vector<std::string> tolerated_examples;

  double same_fraction() const { return rays ? double(same_answer) / double(rays) : 1.0; }
  double clear_same_fraction() const { return clear ? double(clear_same) / double(clear) : 1.0; }
  std::string summary() const;
};

// Checks closest-hit (or any-hit, for OCCLUSION) results against the reference.
Agreement compare_to_reference(const builder::TriangleSoup& soup, double scene_diagonal,
                               std::span<const tracer::Ray> rays, std::span<const tracer::Hit> hits,
                               bool occlusion);

}  // namespace kdt::test
