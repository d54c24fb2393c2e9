#include "builder/record_order.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>

namespace kdt::builder {

std::vector<uint32_t> depth_first_record_order(std::span<const format::Node> nodes,
                                               std::span<uint32_t> leaf_refs, size_t triangle_count) {
  constexpr uint32_t kUnseen = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> new_of_old(triangle_count, kUnseen);
  std::vector<uint32_t> old_of_new;
  old_of_new.reserve(triangle_count);
  std::vector<uint32_t> pending;
  if (!nodes.empty()) pending.push_back(0);
  while (!pending.empty()) {
    const format::Node node = nodes[pending.back()];
    pending.pop_back();
    if (!node.is_leaf()) {
      pending.push_back(node.first_child() + 1);  // above, visited after the whole below subtree
      pending.push_back(node.first_child());
      continue;
    }
    for (uint32_t i = 0; i < node.ref_count(); ++i) {
      const uint32_t old = leaf_refs[node.first_ref + i];
      if (new_of_old[old] == kUnseen) {
        new_of_old[old] = uint32_t(old_of_new.size());
        old_of_new.push_back(old);
      }
    }
  }
  for (size_t old = 0; old < triangle_count; ++old)
    if (new_of_old[old] == kUnseen) {
      new_of_old[old] = uint32_t(old_of_new.size());
      old_of_new.push_back(uint32_t(old));
    }
  // Leaves list disjoint ranges of the reference array; keep each ascending (spec/BUILD.md).
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nodes.size(), size_t(1) << 14), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      if (!nodes[i].is_leaf()) continue;
      const auto first = leaf_refs.begin() + nodes[i].first_ref, end = first + nodes[i].ref_count();
      for (auto ref = first; ref != end; ++ref) *ref = new_of_old[*ref];
      std::sort(first, end);
    }
  });
  return old_of_new;
}

}  // namespace kdt::builder
