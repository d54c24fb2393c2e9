// The SAH cost model of the build (spec/BUILD.md, "Cost model").
#pragma once

#include <cstdint>

#include "builder/clip_box.h"

namespace kdt::builder {

struct CostModel {
  double traversal;     // K_T
  double intersection;  // K_I
  double empty_bonus;   // cost factor (1 - bonus) when one child holds no triangle

  double leaf(uint32_t n) const { return intersection * double(n); }

  // cost(split) = K_T + K_I (P_L N_L + P_R N_R) (1 - bonus if N_L = 0 or N_R = 0),
  // with P = area(child) / area(parent).
  double split(double p_left, double p_right, uint32_t n_left, uint32_t n_right) const {
    const double factor = (n_left == 0 || n_right == 0) ? 1.0 - empty_bonus : 1.0;
    return traversal +
           intersection * (p_left * double(n_left) + p_right * double(n_right)) * factor;
  }
};

// Half the surface area of a box given its extents (the factor 2 cancels in every ratio).
inline double half_area(double dx, double dy, double dz) { return dx * dy + dy * dz + dz * dx; }

// The children's areas of a box split on one axis, as fractions of the box's area: a child whose
// extent on that axis is X has half area X (sum of the other two extents) + their product.
// Precomputed once per node and axis, so that each candidate costs no division.
class SplitAreas {
 public:
  SplitAreas(const double dims[3], int axis)
      : sum_(dims[(axis + 1) % 3] + dims[(axis + 2) % 3]),
        product_(dims[(axis + 1) % 3] * dims[(axis + 2) % 3]),
        inverse_area_(1.0 / half_area(dims[0], dims[1], dims[2])) {}
  double fraction(double extent) const { return (extent * sum_ + product_) * inverse_area_; }

 private:
  double sum_, product_, inverse_area_;
};

inline double half_area(const Box3f& b) {
  return half_area(double(b.hi[0]) - double(b.lo[0]), double(b.hi[1]) - double(b.lo[1]),
                   double(b.hi[2]) - double(b.lo[2]));
}

}  // namespace kdt::builder
