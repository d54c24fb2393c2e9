// kdbuild MESH -o OUT.kdt: builds the SAH kd-tree of a mesh and writes it.
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "builder/build.h"
#include "builder/phase_use.h"
#include "builder/progress_bar.h"
#include "builder/record_source.h"
#include "format/file_io.h"
#include "format/kdt_file.h"
#include "tools/option_checks.h"
#include "tools/tool_errors.h"
#include "tools/version.h"

int main(int argc, char** argv) {
  using kdt::builder::BuildOptions;
  BuildOptions options;
  std::string mesh_path, out_path;
  bool quiet = false;

  CLI::App app{"kdbuild: builds an SAH kd-tree with perfect splits (exact clipping) for a mesh "
               "(OBJ, PLY, OFF, STL) and writes it as a .kdt file. The cost model: "
               "cost(split) = K_T + K_I (P_L N_L + P_R N_R) (1 - bonus if a child is empty), "
               "leaf cost = K_I N; a node becomes a leaf when no split is cheaper. See spec/BUILD.md."};
  kdt::tools::add_version_flag(app, "kdbuild");
  app.add_option("MESH", mesh_path, "input mesh (OBJ, PLY, OFF or STL)")->required();
  app.add_option("-o,--output", out_path, "output .kdt file")->required();
  app.add_option("--traversal-cost", options.traversal_cost, "K_T, cost of one traversal step")
      ->capture_default_str()->check(kdt::tools::positive_number());
  app.add_option("--intersection-cost", options.intersection_cost, "K_I, cost of one ray/triangle test")
      ->capture_default_str()->check(kdt::tools::positive_number());
  app.add_option("--empty-bonus", options.empty_bonus,
                 "cost reduction of a split with an empty child (cost factor 1 - bonus)")
      ->capture_default_str()->check(kdt::tools::number_between(0, 1));
  app.add_option("--leaf-size", options.max_leaf_size,
                 "nodes with at most this many triangles are not split")
      ->capture_default_str()->check(kdt::tools::whole_number(0, UINT32_MAX));
  app.add_option("--max-depth", options.max_depth,
                 "depth limit (root = 0); default -1 = round(8 + 1.3 log2 N)")
      ->capture_default_str()->check(kdt::tools::whole_number(-1, kdt::format::kMaxTreeDepth));
  app.add_option("--binned-above", options.binned_above,
                 "nodes with more triangles choose their plane among bin boundaries (faster, less memory; "
                 "spec/BUILD.md); 0 = the exact sweep everywhere")
      ->capture_default_str()->check(kdt::tools::whole_number(0, UINT32_MAX));
  app.add_option("--threads", options.threads, "worker threads; 0 = all cores (the tree never depends on it)")
      ->capture_default_str()->check(kdt::tools::whole_number(0));
  app.add_option("--memory-limit", options.memory_limit,
                 "stay within this much memory, building in parts where one go would need more (the same tree; "
                 "spec/BUILD.md): a size such as 6G or 512M; refused when the mesh and its tree alone need more; "
                 "0 = no limit")
      ->transform(kdt::tools::byte_size())->default_str("0");
  app.add_flag("--reproducible", options.reproducible,
               "store 0 as build time and thread count, so that the file is byte-identical across runs");
  app.add_flag("--robust", options.robust,
               "also store what exact tracing needs (kdtrace --robust, spec/ROBUST.md): the vertices and the "
               "float filter's bounds, 24 bytes per triangle and 12 per vertex more");
  app.add_flag("--ropes", options.ropes,
               "also store ropes with per-leaf boxes for stackless traversal (kdtrace --traversal ropes, "
               "spec/FORMAT.md ROPES): 48 bytes per leaf and 4 per node more");
  app.add_flag("-q,--quiet", quiet, "no progress bar, no summary and no table of the phases");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;  // --help: 0; every usage error: 1
  }

  if (options.memory_limit > 0 && options.binned_above == 0) {
    std::fprintf(stderr, "kdbuild: --memory-limit needs the binned top levels, which --binned-above 0 turns off\n");
    return 1;
  }

  std::string doing = "loading " + mesh_path;
  try {
    kdt::format::refuse_same_file(out_path, mesh_path, "mesh");
    kdt::builder::TriangleSoup soup;
    std::vector<kdt::builder::PhaseUse> phases;  // load, build_tree's own, write
    kdt::builder::PhaseClock clock(phases);
    clock.start("load");
    {
      kdt::builder::ProgressBar bar("kdbuild: reading " + mesh_path, !quiet && isatty(STDERR_FILENO));
      soup = kdt::builder::load_mesh(mesh_path, [&bar](double fraction) { bar.update(fraction); });
    }
    clock.stop();
    doing = "building the tree of " + mesh_path;
    kdt::builder::BuildReport report;
    kdt::format::TreeData tree;
    {
      kdt::builder::ProgressBar bar("kdbuild " + mesh_path, !quiet && isatty(STDERR_FILENO));
      options.progress = [&bar](double fraction) { bar.update(fraction); };
      options.defer_records = true;  // made as they are written: never all held
      tree = kdt::builder::build_tree(soup, options, &report);
    }
    doing = "writing " + out_path;
    phases.insert(phases.end(), report.phases.begin(), report.phases.end());
    clock.start("write");
    kdt::format::write_tree(out_path, tree, kdt::builder::record_source(soup, tree, options.threads));
    clock.stop();
    if (report.tiny_features > 0)
      std::fprintf(stderr,
                   "kdbuild: warning: %s: %u triangles have an edge shorter than %.0f ulps of their coordinates "
                   "(features float barely resolves where they are); rays near them may be misjudged by the fast "
                   "mode: build with --robust and trace with kdtrace --robust for exact answers\n",
                   mesh_path.c_str(), report.tiny_features, kdt::builder::kTinyEdgeUlps);
    if (!quiet) {
      const auto& s = tree.scene;
      const auto& b = tree.build_info;
      std::printf("kdbuild: %s -> %s: %u triangles (%u degenerate dropped), %u nodes, %u leaves "
                  "(%u empty), depth %u, %.2f refs/triangle, SAH cost %.4f, %.3f s, peak memory %.0f MiB\n",
                  mesh_path.c_str(), out_path.c_str(), s.triangle_count, report.dropped_degenerate,
                  s.node_count, b.leaf_count, b.empty_leaf_count, s.max_depth,
                  double(s.ref_count) / double(s.triangle_count), b.sah_cost, report.seconds,
                  kdt::builder::peak_resident_mib());
      if (report.parts > 0)
        std::fprintf(stderr,
                     "kdbuild: built in %u parts of at most %llu references (the largest %llu), %u passes over "
                     "the mesh\n",
                     report.parts, static_cast<unsigned long long>(report.part_refs),
                     static_cast<unsigned long long>(report.largest_part), report.mesh_passes);
      std::fprintf(stderr, "kdbuild: where the time and memory went:\n%s", kdt::builder::phase_table(phases).c_str());
    }
  } catch (...) {
    return kdt::tools::report_failure("kdbuild: error", doing);
  }
  return 0;
}
