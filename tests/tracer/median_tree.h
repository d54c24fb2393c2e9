// A deliberately simple kd-tree builder for the tracer tests, independent of builder/'s SAH
// build: median splits placed exactly at vertex coordinates (so triangles lie in split planes and
// test rays can start on them), triangles assigned by bounding-box overlap (conservative), nodes
// laid out breadth-first as the format requires.
#pragma once

#include "builder/triangle_soup.h"
#include "format/kdt_file.h"

namespace kdt::test {

struct MedianTreeOptions {
  uint32_t max_leaf = 4;
  uint32_t max_depth = 24;
};

format::TreeData median_tree(const builder::TriangleSoup& soup, MedianTreeOptions options = {});

// One root leaf holding every triangle.
format::TreeData single_leaf_tree(const builder::TriangleSoup& soup);

}  // namespace kdt::test
