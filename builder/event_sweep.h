// Wald & Havran's sweep over one axis's sorted events: the cheapest plane of a node on that axis.
// Shared by the sweep's large nodes (events carried down sorted) and its small ones (events
// sorted afresh from the references' bounds): the same events give the same plane.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>

#include "builder/clip_box.h"
#include "builder/events.h"
#include "builder/sah_cost.h"

namespace kdt::builder {

struct Split {
  double cost = std::numeric_limits<double>::infinity();
  int axis = -1;
  float pos = 0;
  bool planar_left = true;  // triangles flat in the plane go below it
};

// Sweeps the M sorted events EV of axis K of a node with box BOX and N triangles; replaces BEST
// with a cheaper plane if it finds one (ties keep BEST). At each candidate position p:
// N_L = triangles with lower bound < p, N_R = upper bound > p, N_P = flat at p (planar).
// Planes on the node boundary are not candidates (they would not divide the node).
inline void sweep_events(const Box3f& box, int k, const uint64_t* ev, size_t m, uint32_t n, const CostModel& cost,
                         Split& best) {
  if (!(box.lo[k] < box.hi[k])) return;
  const double dims[3] = {double(box.hi[0]) - double(box.lo[0]), double(box.hi[1]) - double(box.lo[1]),
                          double(box.hi[2]) - double(box.lo[2])};
  const SplitAreas areas(dims, k);
  const uint32_t lo_bits = order_bits(box.lo[k]), hi_bits = order_bits(box.hi[k]);
  uint32_t n_left = 0, n_right = n;
  size_t i = 0;
  while (i < m) {
    // The events at one position, in their sorted order: ends, planar events, starts.
    const uint32_t pos_bits = event_pos_bits(ev[i]);
    uint32_t ends = 0, planars = 0, starts = 0;
    do {
      const EventType type = event_type(ev[i]);
      ends += type == EventType::kEnd, planars += type == EventType::kPlanar, starts += type == EventType::kStart;
    } while (++i < m && event_pos_bits(ev[i]) == pos_bits);
    n_right -= planars + ends;
    if (pos_bits > lo_bits && pos_bits < hi_bits) {
      const float p = from_order_bits(pos_bits);
      const double p_left = areas.fraction(double(p) - double(box.lo[k]));
      const double p_right = areas.fraction(double(box.hi[k]) - double(p));
      const double planar_left = cost.split(p_left, p_right, n_left + planars, n_right);
      // Without planar triangles both sides cost the same, and ties go left.
      const double planar_right = planars == 0 ? planar_left : cost.split(p_left, p_right, n_left, n_right + planars);
      const bool left = planar_left <= planar_right;
      const double c = left ? planar_left : planar_right;
      if (c < best.cost) best = {c, k, p, left};
    }
    n_left += starts + planars;
  }
}

}  // namespace kdt::builder
