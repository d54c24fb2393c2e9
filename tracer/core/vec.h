// Tiny float vector helpers for the host+device core (no std:: types, nothing CUDA can't compile).
#pragma once

#include <math.h>

#include "tracer/core/hd.h"

namespace kdt::tracer {

struct Vec3 {
  float x, y, z;
  KDT_HD float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};

KDT_HD Vec3 make_vec3(const float* p) { return Vec3{p[0], p[1], p[2]}; }
KDT_HD Vec3 operator+(Vec3 a, Vec3 b) { return Vec3{a.x + b.x, a.y + b.y, a.z + b.z}; }
KDT_HD Vec3 operator-(Vec3 a, Vec3 b) { return Vec3{a.x - b.x, a.y - b.y, a.z - b.z}; }
KDT_HD Vec3 operator*(float s, Vec3 a) { return Vec3{s * a.x, s * a.y, s * a.z}; }
KDT_HD float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
KDT_HD Vec3 cross(Vec3 a, Vec3 b) {
  return Vec3{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// Finite: neither infinite nor NaN (x - x is 0 only for finite x), without <cmath>.
KDT_HD bool is_finite(float x) { return x - x == 0.0f; }

KDT_HD float min_f(float a, float b) { return a < b ? a : b; }
KDT_HD float max_f(float a, float b) { return a > b ? a : b; }
KDT_HD float abs_f(float a) { return fabsf(a); }  // a sign-bit mask, never a branch
KDT_HD double abs_d(double a) { return fabs(a); }

inline constexpr float kInfinity = __builtin_huge_valf();
inline constexpr float kFloatMax = 3.402823466e+38f;
inline constexpr double kDoubleMax = 1.7976931348623157e+308;

}  // namespace kdt::tracer
