// The main() of the small table tools of bench/ (rope_walk, robust_passes): for each mesh given,
// its tree (OPTIONS) and benchmark ray sets (spec/RAYS.md), then ROW(mesh, set, tree, rays) for
// the primary, diffuse and ao sets, after the table's HEADER. Returns the exit status.
#pragma once

#include <cstdio>
#include <exception>
#include <string>
#include <utility>

#include "builder/build.h"
#include "tracer/host_tree.h"
#include "tracer/ray_sets.h"

namespace kdt::bench {

template <class Row>
int for_each_benchmark_set(int argc, char** argv, const char* tool, const char* header,
                           const builder::BuildOptions& options, Row&& row) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MESH...\n", tool);
    return 1;
  }
  try {
    std::fputs(header, stdout);
    for (int a = 1; a < argc; ++a) {
      const format::TreeData tree = builder::build_tree(builder::load_mesh(argv[a]), options);
      const format::TreeView view = format::view_of(tree);
      const tracer::TreeRef ref = tracer::ref_of(view);
      const tracer::BenchmarkRaySets sets = tracer::make_benchmark_rays(view);
      std::string name = argv[a];
      name = name.substr(name.find_last_of('/') + 1);
      for (const auto& [set, rays] : {std::pair{"primary", &sets.primary}, {"diffuse", &sets.diffuse}, {"ao", &sets.ao}}) {
        std::fprintf(stderr, "%s: %s, %s rays\n", tool, name.c_str(), set);
        row(name.c_str(), set, ref, *rays);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return 1;
  }
  return 0;
}

}  // namespace kdt::bench
