// The tree invariants a tracer relies on: after these pass, a walk from the root visits every
// node exactly once, never leaves the arrays and never goes deeper than the recorded maximum.
#include <cmath>
#include <cstdlib>

#include "format/checks.h"

namespace kdt::format::detail {
namespace {

const char* const kTreeChecks[] = {"scene counts", "scene bounds", "max depth",
                                   "nodes",        "leaf ranges",  "references",
                                   "face ids",     "triangles",    "build info",
                                   "record scale", "robust records", "depth", "ropes"};

std::string str(uint64_t v) { return std::to_string(v); }

std::string check_counts(const TreeView& v) {
  const SceneInfo& s = *v.scene;
  if (s.node_count != v.nodes.size())
    return "section SCENE: node count " + str(s.node_count) + " does not match section NODES (" +
           str(v.nodes.size()) + " nodes)";
  if (s.ref_count != v.leaf_refs.size())
    return "section SCENE: reference count " + str(s.ref_count) +
           " does not match section LEAF_REFS (" + str(v.leaf_refs.size()) + " references)";
  if (s.triangle_count != v.record_count())
    return "section SCENE: triangle count " + str(s.triangle_count) +
           " does not match section TRIANGLES (" + str(v.record_count()) + " records)";
  if (!v.face_ids.empty() && v.face_ids.size() != s.triangle_count)
    return "section FACE_IDS: " + str(v.face_ids.size()) + " ids for " + str(s.triangle_count) +
           " triangle records";
  if (v.nodes.empty()) return "section NODES: empty (a tree has at least its root)";
  return {};
}

std::string check_bounds(const SceneInfo& s) {
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(s.bounds_min[k]) || !std::isfinite(s.bounds_max[k]))
      return "section SCENE: the scene box is not finite";
    if (!(s.bounds_min[k] <= s.bounds_max[k]))
      return "section SCENE: the scene box has min > max on axis " + str(k);
    if (!std::isfinite(s.frame_origin[k])) return "section SCENE: the frame origin is not finite";
  }
  return {};
}

// Every inner node: finite split, both children in range and after it; every node but the root
// has exactly one parent. Together: the nodes form one tree rooted at 0.
std::string check_nodes(std::span<const Node> nodes) {
  const uint64_t n = nodes.size();
  std::vector<uint8_t> parents(n, 0);
  for (uint64_t i = 0; i < n; ++i) {
    const Node& node = nodes[i];
    if (node.is_leaf()) continue;
    const std::string at = "section NODES: node " + str(i);
    if (!std::isfinite(node.split)) return at + ": split position is not finite";
    const uint64_t first = node.first_child();
    if (first <= i)
      return at + ": child index " + str(first) + " is not greater than its parent's index";
    if (first + 1 >= n)
      return at + ": child index " + str(first) + " out of range (" + str(n) + " nodes)";
    for (uint64_t c = first; c <= first + 1; ++c)
      if (++parents[c] > 1) return at + ": node " + str(c) + " already has another parent";
  }
  for (uint64_t i = 1; i < n; ++i)
    if (parents[i] == 0) return "section NODES: node " + str(i) + " has no parent";
  return {};
}

std::string check_leaf_ranges(const TreeView& v) {
  for (uint64_t i = 0; i < v.nodes.size(); ++i) {
    const Node& node = v.nodes[i];
    if (!node.is_leaf()) continue;
    const uint64_t end = uint64_t(node.first_ref) + node.ref_count();
    if (end > v.leaf_refs.size())
      return "section NODES: leaf " + str(i) + " references [" + str(node.first_ref) + ", " +
             str(end) + "), past the end of section LEAF_REFS (" + str(v.leaf_refs.size()) +
             " references)";
  }
  return {};
}

std::string check_references(const TreeView& v) {
  for (uint64_t i = 0; i < v.leaf_refs.size(); ++i)
    if (v.leaf_refs[i] >= v.record_count())
      return "section LEAF_REFS: reference " + str(i) + " is " + str(v.leaf_refs[i]) +
             ", not below the triangle count " + str(v.record_count());
  return {};
}

std::string check_face_ids(const TreeView& v) {
  const uint32_t faces = v.scene->mesh_face_count;
  if (v.face_ids.empty()) {
    if (v.record_count() > faces)
      return "section SCENE: " + str(v.record_count()) + " triangle records but " + str(faces) +
             " mesh faces, and no FACE_IDS section (identity)";
    return {};
  }
  for (uint64_t i = 0; i < v.face_ids.size(); ++i)
    if (v.face_ids[i] >= faces)
      return "section FACE_IDS: id " + str(i) + " is " + str(v.face_ids[i]) +
             ", not below the mesh face count " + str(faces);
  return {};
}

}  // namespace

std::string check_triangles(std::span<const TriangleRecord> triangles, uint64_t first) {
  for (uint64_t i = 0; i < triangles.size(); ++i) {
    const TriangleRecord& t = triangles[i];
    bool finite = true;
    for (const auto& edge : t.edge)
      for (float x : edge) finite = finite && std::isfinite(x);
    for (int k = 0; k < 3; ++k) finite = finite && std::isfinite(t.v0[k]) && std::isfinite(t.normal[k]);
    if (!finite) return "section TRIANGLES: record " + str(first + i) + " has a non-finite value";
  }
  return {};
}

namespace {

std::string check_build_info(const BuildInfo* b) {
  if (!b) return {};
  auto cost = [](double c) { return std::isfinite(c) && c >= 0; };
  if (!cost(b->traversal_cost) || !cost(b->intersection_cost))
    return "section BUILD_INFO: the SAH costs are not finite non-negative numbers";
  if (!std::isfinite(b->empty_bonus) || !std::isfinite(b->build_seconds) ||
      !std::isfinite(b->sah_cost))
    return "section BUILD_INFO: a statistic is not finite";
  return {};
}

// ROBUST_RECORDS and VERTICES: both or neither; one record per triangle; indices in range; finite
// vertices and finite, non-negative bounds.
std::string check_robust(const TreeView& v) {
  if (v.robust_records.empty() && v.vertices.empty()) return {};
  if (v.robust_records.empty() || v.vertices.empty())
    return std::string("section ") + (v.vertices.empty() ? "VERTICES" : "ROBUST_RECORDS") +
           ": missing (the robust sections come together)";
  if (v.robust_records.size() != v.record_count())
    return "section ROBUST_RECORDS: " + str(v.robust_records.size()) + " records for " + str(v.record_count()) +
           " triangle records";
  const uint64_t vertex_count = v.vertices.size() / 3;
  for (uint64_t i = 0; i < v.vertices.size(); ++i)
    if (!std::isfinite(v.vertices[i])) return "section VERTICES: vertex " + str(i / 3) + " is not finite";
  for (uint64_t r = 0; r < v.robust_records.size(); ++r) {
    const RobustRecord& rr = v.robust_records[r];
    for (const uint32_t index : rr.vertex)
      if (index >= vertex_count)
        return "section ROBUST_RECORDS: record " + str(r) + " names vertex " + str(index) + " of " + str(vertex_count);
    if (!(rr.moment_bound >= 0 && rr.edge_bound >= 0) || !std::isfinite(rr.moment_bound) || !std::isfinite(rr.edge_bound))
      return "section ROBUST_RECORDS: record " + str(r) + " has a bound that is not a finite non-negative number";
  }
  return {};
}

// Needs check_nodes: children come after parents, so depths follow in index order.
std::string check_depth(const TreeView& v) {
  std::vector<uint32_t> depth(v.nodes.size(), 0);
  const uint32_t recorded = v.scene->max_depth;
  for (uint64_t i = 0; i < v.nodes.size(); ++i) {
    const Node& node = v.nodes[i];
    if (node.is_leaf()) {
      if (depth[i] > recorded)
        return "section NODES: leaf " + str(i) + " is at depth " + str(depth[i]) +
               ", deeper than the recorded maximum " + str(recorded) + " (section SCENE)";
      continue;
    }
    depth[node.first_child()] = depth[node.first_child() + 1] = depth[i] + 1;
  }
  return {};
}

}  // namespace

void skip_tree_checks(CheckLog& log, const char* prerequisite) {
  for (const char* check : kTreeChecks) log.skip(check, prerequisite);
}

void check_tree(const TreeView& v, CheckLog& log) {
  if (!log.record("scene counts", check_counts(v))) {
    for (const char* check : kTreeChecks)
      if (std::string(check) != "scene counts") log.skip(check, "scene counts");
    return;
  }
  log.record("scene bounds", check_bounds(*v.scene));
  log.record("max depth", v.scene->max_depth <= kMaxTreeDepth ? "" :
             "section SCENE: recorded maximum depth " + str(v.scene->max_depth) +
             " exceeds the format's limit " + str(kMaxTreeDepth));
  const bool tree_ok = log.record("nodes", check_nodes(v.nodes));
  log.record("leaf ranges", check_leaf_ranges(v));
  log.record("references", check_references(v));
  log.record("face ids", check_face_ids(v));
  log.record("triangles", check_triangles(v.triangles, 0));
  log.record("build info", check_build_info(v.build_info));
  log.record("record scale", std::abs(v.record_scale_log2) <= kMaxRecordScaleLog2 ? "" :
             "section RECORD_SCALE: scale 2^" + std::to_string(v.record_scale_log2) + " beyond 2^" +
             str(kMaxRecordScaleLog2) + " either way");
  log.record("robust records", check_robust(v));
  if (tree_ok) {
    log.record("depth", check_depth(v));
    log.record("ropes", check_ropes(v));
  } else {
    log.skip("depth", "nodes");
    log.skip("ropes", "nodes");
  }
}

}  // namespace kdt::format::detail
