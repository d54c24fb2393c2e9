#include "exact_oracle.h"

#include <variant>

#include "builder/triangle_soup.h"

namespace kdt::test {

std::vector<ExactPoint> exact_clip_points(const Tri& t, const Box3f& b) {
  using K = CGAL::Exact_predicates_exact_constructions_kernel;
  const auto p = [](const Vec3f& v) { return K::Point_3(v[0], v[1], v[2]); };
  const K::Iso_cuboid_3 box(K::Point_3(b.lo[0], b.lo[1], b.lo[2]), K::Point_3(b.hi[0], b.hi[1], b.hi[2]));
  const auto result = CGAL::intersection(K::Triangle_3(p(t[0]), p(t[1]), p(t[2])), box);
  if (!result) return {};
  std::vector<K::Point_3> points;
  struct Collect {
    std::vector<K::Point_3>& out;
    void operator()(const K::Point_3& q) const { out.push_back(q); }
    void operator()(const K::Segment_3& s) const { out.push_back(s.source()), out.push_back(s.target()); }
    void operator()(const K::Triangle_3& tr) const {
      for (int i = 0; i < 3; ++i) out.push_back(tr.vertex(i));
    }
    void operator()(const std::vector<K::Point_3>& poly) const { out.insert(out.end(), poly.begin(), poly.end()); }
  };
  boost::apply_visitor(Collect{points}, *result);
  std::vector<ExactPoint> out;
  for (const auto& q : points) out.push_back({CGAL::exact(q[0]), CGAL::exact(q[1]), CGAL::exact(q[2])});
  return out;
}

std::optional<ExactBounds> exact_clip_bounds(const Tri& t, const Box3f& b) {
  const std::vector<ExactPoint> points = exact_clip_points(t, b);
  if (points.empty()) return std::nullopt;
  ExactBounds eb;
  for (int k = 0; k < 3; ++k) {
    eb.lo[k] = eb.hi[k] = points[0][k];
    for (const auto& q : points) {
      if (q[k] < eb.lo[k]) eb.lo[k] = q[k];
      if (q[k] > eb.hi[k]) eb.hi[k] = q[k];
    }
  }
  return eb;
}

// Visits every node with its box, walking down from the scene box.
static void for_each_node(const format::TreeData& tree,
                          const std::function<void(uint32_t, const Box3f&, const format::Node&)>& visit) {
  Box3f root;
  for (int k = 0; k < 3; ++k) root.lo[k] = tree.scene.bounds_min[k], root.hi[k] = tree.scene.bounds_max[k];
  std::vector<std::pair<uint32_t, Box3f>> stack{{0, root}};
  while (!stack.empty()) {
    const auto [index, box] = stack.back();
    stack.pop_back();
    const format::Node& n = tree.nodes.at(index);
    visit(index, box, n);
    if (n.is_leaf()) continue;
    Box3f below = box, above = box;
    below.hi[n.axis()] = n.split;
    above.lo[n.axis()] = n.split;
    stack.push_back({n.first_child(), below});
    stack.push_back({n.first_child() + 1, above});
  }
}

void for_each_leaf(const format::TreeData& tree,
                   const std::function<void(uint32_t, const Box3f&, std::span<const uint32_t>)>& visit) {
  for_each_node(tree, [&](uint32_t index, const Box3f& box, const format::Node& n) {
    if (n.is_leaf())
      visit(index, box, std::span<const uint32_t>(tree.leaf_refs).subspan(n.first_ref, n.ref_count()));
  });
}

double tree_sah_cost(const format::TreeData& tree, double traversal_cost, double intersection_cost) {
  const auto area = [](const Box3f& b) {
    const double d[3] = {double(b.hi[0]) - b.lo[0], double(b.hi[1]) - b.lo[1], double(b.hi[2]) - b.lo[2]};
    return d[0] * d[1] + d[1] * d[2] + d[2] * d[0];
  };
  double root_area = 0, cost = 0;
  for_each_node(tree, [&](uint32_t index, const Box3f& box, const format::Node& n) {
    if (index == 0) root_area = area(box);
    const double weight = n.is_leaf() ? intersection_cost * double(n.ref_count()) : traversal_cost;
    cost += weight * area(box) / root_area;
  });
  return cost;
}

std::vector<Tri> kept_triangles(const builder::TriangleSoup& soup, const format::TreeData& tree) {
  std::vector<Tri> out;
  for (uint32_t r = 0; r < tree.scene.triangle_count; ++r) {
    const uint32_t f = tree.face_ids.empty() ? r : tree.face_ids[r];
    const auto& t = soup.triangles.at(f);
    out.push_back({soup.vertices[t[0]], soup.vertices[t[1]], soup.vertices[t[2]]});
  }
  return out;
}

}  // namespace kdt::test
