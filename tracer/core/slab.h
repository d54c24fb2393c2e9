// Ray / axis-aligned box clip (slab test), robust to signed-zero direction components.
#pragma once

#include "tracer/core/hd.h"
#include "tracer/core/ray_setup.h"

namespace kdt::tracer {

struct Interval {
  float t0, t1;
};

// Outward rounding margin of the clip (relative, as pbrt's gamma(3) on the far distance).
inline constexpr float kBoxClipMargin = 4.0f * 5.96e-08f;

// T moved by the margin away from zero (SIGN -1: down, +1: up). An infinite T stays as it is: its
// margin would make it NaN (inf - inf), and a NaN bound would drop its slab from the clip.
KDT_HD float widened(float t, float sign) {
  const float w = t + sign * (abs_f(t) * kBoxClipMargin);
  return w == w ? w : t;
}

// Clips [tmin, tmax] to the box. Returns false when the ray misses it (or the interval is empty).
// Parallel axes test the origin against the slab directly (an origin on the slab face is inside).
// The interval is widened by a few ulps so that rounding never skips a hit on a box face; hits
// themselves are accepted against the ray's own [tmin, tmax], never against this interval.
KDT_HD bool clip_to_box(const PreparedRay& r, float tmin, float tmax, const float* bmin,
                        const float* bmax, Interval& out) {
  float t0 = tmin, t1 = tmax;
  for (int a = 0; a < 3; ++a) {
    const float o = r.o[a];
    if (r.parallel[a]) {
      if (o < bmin[a] || o > bmax[a]) return false;
      continue;
    }
    float tn = (bmin[a] - o) * r.inv_d[a];
    float tf = (bmax[a] - o) * r.inv_d[a];
    if (r.inv_d[a] < 0.0f) {
      const float s = tn;
      tn = tf;
      tf = s;
    }
    tn = widened(tn, -1.0f);
    tf = widened(tf, 1.0f);
    t0 = tn > t0 ? tn : t0;
    t1 = tf < t1 ? tf : t1;
  }
  if (!(t0 <= t1)) return false;
  out.t0 = t0;
  out.t1 = t1;
  return true;
}

}  // namespace kdt::tracer
