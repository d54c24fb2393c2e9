// The nodes in cache-line treelets (tracer/node_lines.h): the same tree, renumbered. Every node of
// the file is reachable exactly once, sibling pairs stay adjacent and never straddle a line, the
// leaves are the file's, and a ray's descent crosses fewer lines than in the file's order. (That
// tracing on them gives the file order's hits bit for bit is checked by every reference test,
// tests/tracer/trace_helpers.h.)
#include <catch2/catch.hpp>

#include <algorithm>
#include <tuple>
#include <vector>

#include "builder/build.h"
#include "test_meshes.h"
#include "trace_helpers.h"
#include "tracer/node_lines.h"

using namespace kdt;
using namespace kdt::test;

namespace {

using LeafKey = std::tuple<uint32_t, uint32_t, uint32_t>;  // depth, first_ref, count

// The leaves reachable from node 0 of NODES, with their depths, sorted; counts the inner nodes.
std::vector<LeafKey> leaves_of(const format::Node* nodes, size_t count, size_t& inner, size_t& bad_pairs) {
  std::vector<LeafKey> leaves;
  std::vector<std::pair<uint32_t, uint32_t>> todo{{0u, 0u}};
  inner = bad_pairs = 0;
  while (!todo.empty()) {
    const auto [i, depth] = todo.back();
    todo.pop_back();
    const format::Node node = nodes[i];
    if (node.is_leaf()) {
      leaves.emplace_back(depth, node.first_ref, node.ref_count());
      continue;
    }
    ++inner;
    const uint32_t c = node.first_child();
    if (c + 1 >= count) {
      ++bad_pairs;
      continue;
    }
    todo.emplace_back(c, depth + 1);
    todo.emplace_back(c + 1, depth + 1);
  }
  std::sort(leaves.begin(), leaves.end());
  return leaves;
}

// Distinct 64-byte lines read on the way from the root to each leaf below node I, summed over
// the leaves (LINES: those read on the way to I, the deepest last).
void sum_lines_per_path(const format::Node* nodes, uint32_t i, std::vector<uint32_t>& lines, double& sum,
                        size_t& paths) {
  const uint32_t line = i / 8;
  const bool new_line = std::find(lines.begin(), lines.end(), line) == lines.end();
  if (new_line) lines.push_back(line);
  if (nodes[i].is_leaf()) {
    sum += double(lines.size());
    ++paths;
  } else {
    sum_lines_per_path(nodes, nodes[i].first_child(), lines, sum, paths);
    sum_lines_per_path(nodes, nodes[i].first_child() + 1, lines, sum, paths);
  }
  if (new_line) lines.pop_back();
}

// Mean number of distinct 64-byte lines read on the way from the root to a leaf.
double mean_lines_per_path(const format::Node* nodes) {
  std::vector<uint32_t> lines;
  double sum = 0;
  size_t paths = 0;
  sum_lines_per_path(nodes, 0, lines, sum, paths);
  return sum / double(paths);
}

}  // namespace

TEST_CASE("node lines hold the file's tree, pairs adjacent and within a line", "[tracer][node_lines]") {
  for (const char* name : {"bunny_res4.ply", "spot.ply", "teapot.ply"}) {
    SECTION(name) {
      const auto soup = builder::load_mesh(mesh_path(name));
      const auto tree = builder::build_tree(soup, {});
      const tracer::TreeRef ref = tracer::ref_of(format::view_of(tree));
      const tracer::NodeLines lines = tracer::make_node_lines(ref);
      CHECK(lines.count % 8 == 0);
      CHECK(reinterpret_cast<uintptr_t>(lines.nodes.get()) % 64 == 0);
      size_t file_inner = 0, line_inner = 0, bad = 0;
      const auto file_leaves = leaves_of(tree.nodes.data(), tree.nodes.size(), file_inner, bad);
      REQUIRE(bad == 0);
      const auto line_leaves = leaves_of(lines.nodes.get(), lines.count, line_inner, bad);
      CHECK(bad == 0);
      CHECK(line_inner == file_inner);
      CHECK(line_leaves == file_leaves);  // same leaves at the same depths: the same tree
      CHECK(file_inner + file_leaves.size() == tree.nodes.size());
      // Pairs start at even positions, so a pair never straddles a 64-byte line.
      size_t odd = 0;
      for (size_t i = 0; i < lines.count; ++i)
        if (!lines.nodes[i].is_leaf() && lines.nodes[i].first_child() % 2 != 0) ++odd;
      CHECK(odd == 0);
      CHECK(lines.count <= tree.nodes.size() * 2);  // padding stays bounded
      const double file_lines = mean_lines_per_path(tree.nodes.data());
      const double treelet_lines = mean_lines_per_path(lines.nodes.get());
      INFO("lines per root-to-leaf path: file order " << file_lines << ", treelets " << treelet_lines);
      CHECK(treelet_lines < 0.7 * file_lines);
    }
  }
}

TEST_CASE("a tree that is a single leaf has a single line", "[tracer][node_lines]") {
  format::TreeData tree = format::TreeData{};
  tree.nodes = {format::Node::make_leaf(0, 0)};
  tracer::TreeRef ref;
  ref.nodes = tree.nodes.data();
  ref.node_count = 1;
  const tracer::NodeLines lines = tracer::make_node_lines(ref);
  REQUIRE(lines.count == 8);
  CHECK(lines.nodes[0].is_leaf());
  CHECK(lines.nodes[0].ref_count() == 0);
}
