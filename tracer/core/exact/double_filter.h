// The double-precision stage between the robust mode's float filter and its expansions
// (spec/ROBUST.md): the same sums of products as predicates.h builds exactly, evaluated in plain
// double with a bound on their error, so that a sign is known without expansion arithmetic
// wherever the value is not within that bound of zero.
//
// Why the bound holds. Each term is a * b where a (a product of two floats, times +-1) and b (a
// float, or a product of two floats) are exact doubles; p = fl(a b) = a b (1 + e), |e| <= u with
// u = 2^-53. Floats lie within 2^+-150, so every product stays far inside double's normal range
// (no underflow, no overflow). Summing n terms one after the other adds at most
// gamma_(n-1) sum |p_i|, gamma_k = k u / (1 - k u). So |value - exact| <= (u + gamma_(n-1) (1 + u))
// sum |a_i b_i|, and the computed magnitude (the same sum of |p_i|, rounded likewise) is at least
// (1 - u)(1 - gamma_(n-1)) sum |a_i b_i|. For n <= 64 terms the error is therefore below
// (n + 1) u magnitude; sign() asks for twice that and more (the bound's own rounding is far below).
#pragma once

#include "tracer/core/hd.h"

namespace kdt::tracer::exact {

class DoubleFilter {
 public:
  // Adds a * b: the interface of Expansion::add_product, for the builders of predicates.h.
  KDT_HD void add_product(double a, double b) {
    const double p = a * b;
    value_ += p;
    magnitude_ += p < 0.0 ? -p : p;
    ++terms_;
  }

  // The sign of the exact sum where the double value decides it, else 0 (undecided: ask the
  // expansion; an exact zero is always undecided here).
  KDT_HD int sign() const {
    const double bound = double(2 * terms_ + 4) * 0x1p-53 * magnitude_;
    if (value_ > bound) return 1;
    if (value_ < -bound) return -1;
    return 0;
  }

 private:
  double value_ = 0.0, magnitude_ = 0.0;
  int terms_ = 0;
};

}  // namespace kdt::tracer::exact
