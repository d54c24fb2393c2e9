// Per-ray values computed once and shared by the slab clip and the traversal.
#pragma once

#include "tracer/core/hd.h"
#include "tracer/core/ray.h"
#include "tracer/core/vec.h"

namespace kdt::tracer {

struct PreparedRay {
  float o[3];      // world origin (arrays, not Vec3: indexed by the split axis in the traversal)
  float d[3];      // direction as given (not normalised)
  float inv_d[3];  // 1 / d; meaningless where parallel[axis]
  // True where the direction component is +0, -0 or so small that 1/d overflows: the ray is then
  // treated as parallel to that axis' planes, so no 0 * inf = NaN can ever reach a comparison.
  bool parallel[3];
  bool valid;  // origin, direction and interval finite / ordered (tmax may be +inf)
};

KDT_HD PreparedRay prepare_ray(const Ray& ray) {
  PreparedRay p;
  for (int a = 0; a < 3; ++a) {
    p.o[a] = ray.o[a];
    p.d[a] = ray.d[a];
  }
  p.valid = is_finite(ray.o[0]) && is_finite(ray.o[1]) && is_finite(ray.o[2]) &&
            is_finite(ray.d[0]) && is_finite(ray.d[1]) && is_finite(ray.d[2]) &&
            is_finite(ray.tmin) && ray.tmax >= ray.tmin;  // false for a NaN tmax
  for (int a = 0; a < 3; ++a) {
    const float inv = 1.0f / (ray.d[a] == 0.0f ? 1.0f : ray.d[a]);
    p.parallel[a] = ray.d[a] == 0.0f || !(abs_f(inv) <= kFloatMax);
    p.inv_d[a] = p.parallel[a] ? 0.0f : inv;
  }
  if (p.parallel[0] && p.parallel[1] && p.parallel[2]) p.valid = false;  // zero direction
  return p;
}

}  // namespace kdt::tracer
