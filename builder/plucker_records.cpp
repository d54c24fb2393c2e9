#include "builder/plucker_records.h"

#include <algorithm>
#include <cmath>

namespace kdt::builder {
namespace {

using Vec3d = std::array<double, 3>;

Vec3d relative(const Vec3f& p, const std::array<float, 3>& origin, int scale_log2) {
  // float - float is exact in double for the ranges a float holds, and so is the power-of-two scale.
  // ldexp is a library call; unscaled records (the usual case) skip it, with the same bits.
  Vec3d r;
  for (int k = 0; k < 3; ++k) r[k] = double(p[k]) - origin[k];
  if (scale_log2 != 0)
    for (int k = 0; k < 3; ++k) r[k] = std::ldexp(r[k], -scale_log2);
  return r;
}

void store_line(const Vec3d& from, const Vec3d& to, float* out) {
  // Canonical order: the lexicographically smaller endpoint first.
  const bool flip = std::lexicographical_compare(to.begin(), to.end(), from.begin(), from.end());
  const Vec3d& p = flip ? to : from;
  const Vec3d& q = flip ? from : to;
  const double d[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
  const double m[3] = {p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]};
  const float sign = flip ? -1.0f : 1.0f;
  for (int k = 0; k < 3; ++k) {
    out[k] = sign * float(d[k]);
    out[3 + k] = sign * float(m[k]);
  }
}

}  // namespace

format::TriangleRecord make_record(const Vec3f& a, const Vec3f& b, const Vec3f& c,
                                   const std::array<float, 3>& origin, int scale_log2) {
  const Vec3d v[3] = {relative(a, origin, scale_log2), relative(b, origin, scale_log2), relative(c, origin, scale_log2)};
  format::TriangleRecord r{};
  for (int i = 0; i < 3; ++i) store_line(v[i], v[(i + 1) % 3], r.edge[i]);
  const double e1[3] = {v[1][0] - v[0][0], v[1][1] - v[0][1], v[1][2] - v[0][2]};
  const double e2[3] = {v[2][0] - v[0][0], v[2][1] - v[0][1], v[2][2] - v[0][2]};
  const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                       e1[0] * e2[1] - e1[1] * e2[0]};
  for (int k = 0; k < 3; ++k) {
    r.v0[k] = float(v[0][k]);
    r.normal[k] = float(n[k]);
  }
  return r;
}

}  // namespace kdt::builder
