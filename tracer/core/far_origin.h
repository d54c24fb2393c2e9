// Rays that start far from the scene, moved along their own line to near it before tracing.
//
// Why: the traversal's split slacks grow with the origin's distance (they bound the rounding of
// (split - o) / d), so that from about 10^6 scene sizes away every split looks crossed and a ray
// visits the whole tree; and the Plücker test's ray moment o x d grows with it too, until its
// rounding decides the test. A ray is a line given by its floats; moving its origin along that
// line, exactly, changes neither, and makes both small again.
//
// How: step to the box's entry distance rounded to a float, tf, so that o + tf d is exact in
// double (tf d has 48 significant bits, and o + tf d nearly cancels on the axes the ray travels
// along, so the sum fits 53 bits); each step brings the origin about 2^24 times closer, and a few
// steps reach the box from anywhere a float can be. Then the origin is rounded to float once
// (the only rounding: a fraction of an ulp of the scene's own coordinates) and the query's
// interval and the hit's distance are shifted by the steps' sum.
#pragma once

#include "tracer/core/hd.h"
#include "tracer/core/ray.h"
#include "tracer/core/ray_setup.h"
#include "tracer/core/tree_ref.h"

namespace kdt::tracer {

// An origin counts as far beyond this many scene radii from the scene box's centre.
inline constexpr float kFarOriginRadii = 2048.0f;

// Whether an origin is far from TREE's box: some coordinate beyond kFarOriginRadii radii from the
// centre (the lane kernels run the same float test in vectors).
struct FarOriginTest {
  float centre[3];
  float limit;
  KDT_HD explicit FarOriginTest(const TreeRef& tree) {
    float radius = 0.0f;
    for (int a = 0; a < 3; ++a) {
      centre[a] = 0.5f * tree.bounds_min[a] + 0.5f * tree.bounds_max[a];
      radius = max_f(radius, 0.5f * tree.bounds_max[a] - 0.5f * tree.bounds_min[a]);
    }
    limit = kFarOriginRadii * radius;
  }
  KDT_HD bool far(const float* o) const {
    return (abs_f(o[0] - centre[0]) > limit) | (abs_f(o[1] - centre[1]) > limit) | (abs_f(o[2] - centre[2]) > limit);
  }
};

// Moves RAY's origin (valid, far) along its line to about the box's entry, exactly (see above).
// Returns the distance moved, in units of the direction. A line that misses the box (decided in
// double from the exact origin: the float clip's relative margins, at such distances, are larger
// than the scene) makes the ray invalid.
KDT_HD double move_far_origin(const TreeRef& tree, PreparedRay& ray) {
  const FarOriginTest test(tree);
  double o[3] = {ray.o[0], ray.o[1], ray.o[2]};
  double moved = 0.0;
  for (int step = 0; step < 8; ++step) {
    double entry = -kDoubleMax, exit = kDoubleMax;
    bool misses = false;
    for (int a = 0; a < 3; ++a) {
      if (ray.parallel[a]) {
        misses = misses || o[a] < tree.bounds_min[a] || o[a] > tree.bounds_max[a];
        continue;
      }
      const double t_lo = (double(tree.bounds_min[a]) - o[a]) / double(ray.d[a]);
      const double t_hi = (double(tree.bounds_max[a]) - o[a]) / double(ray.d[a]);
      const double near = t_lo < t_hi ? t_lo : t_hi, far = t_lo < t_hi ? t_hi : t_lo;
      entry = entry > near ? entry : near;
      exit = exit < far ? exit : far;
    }
    // The double slab distances are off by a few ulps of their size: a line that passes closer to
    // the box than that is kept.
    const double slack = 0x1p-40 * (abs_d(entry) + abs_d(exit));
    if (misses || !(entry <= exit + slack)) {
      ray.valid = false;
      break;
    }
    const float step_t = float(entry);
    if (!(step_t > 0.0f) || !(step_t <= kFloatMax)) break;  // there (or beyond float distances)
    for (int a = 0; a < 3; ++a) o[a] = o[a] + double(step_t) * double(ray.d[a]);
    moved += double(step_t);
    const float at[3] = {float(o[0]), float(o[1]), float(o[2])};
    if (!test.far(at)) break;
  }
  for (int a = 0; a < 3; ++a) ray.o[a] = float(o[a]);
  return moved;
}

// A distance along the ray as seen from its origin moved by MOVED, and back.
KDT_HD float moved_distance(float t, double moved) { return moved == 0.0 ? t : float(double(t) - moved); }
KDT_HD Hit unmoved_hit(Hit h, double moved) {
  if (moved != 0.0 && h.prim != kNoHit) h.t = float(double(h.t) + moved);
  return h;
}

}  // namespace kdt::tracer
