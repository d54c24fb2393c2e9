// build_tree: drop degenerate triangles, build, lay out, add records, scene and build info.
#include "builder/build.h"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <chrono>
#include <climits>
#include <memory>
#include <optional>
#include <string>

#include "builder/bfs_layout.h"
#include "builder/degenerate.h"
#include "builder/mesh_triangles.h"
#include "builder/parts_build.h"
#include "builder/phase_use.h"
#include "builder/plucker_records.h"
#include "builder/record_order.h"
#include "builder/robust_records.h"
#include "builder/ropes.h"
#include "builder/sweep_build.h"
#include "format/tree_stats.h"

namespace kdt::builder {
namespace {

// The scales kdt traces exactly enough (spec/BUILD.md, "Scale limits"): coordinates up to 2^120
// in magnitude, so that sums and differences of two stay finite with room for a ray's terms, and
// a box at least 2^-100 across, so that node boxes and split distances stay far above the
// subnormal floats, whose fixed absolute rounding the traversal's relative slacks do not cover.
constexpr int kMaxCoordinateLog2 = 120, kMinExtentLog2 = -100;

void check_scale_limits(const Box3f& box, const std::string& name) {
  double extent = 0;
  for (int k = 0; k < 3; ++k) {
    for (const float c : {box.lo[k], box.hi[k]})
      if (std::fabs(c) > std::ldexp(1.0, kMaxCoordinateLog2))
        throw InputError(name + ": a coordinate of " + std::to_string(c) + " is beyond kdt's limit of 2^" +
                         std::to_string(kMaxCoordinateLog2) + " (about 1.3e36) in magnitude; scale the mesh down");
    extent = std::max(extent, double(box.hi[k]) - double(box.lo[k]));
  }
  if (extent < std::ldexp(1.0, kMinExtentLog2)) {
    char size[32];
    std::snprintf(size, sizeof size, "%.3g", extent);
    throw InputError(name + ": the mesh is " + size + " across, below kdt's limit of 2^" +
                     std::to_string(kMinExtentLog2) + " (about 7.9e-31); scale the mesh up");
  }
}

// Records are scaled only where unscaled ones would leave float's comfortable range (their
// moments go as the size squared, the distance's numerator as its cube): the power of two that
// brings the largest relative coordinate below 1, or 0 for sizes between 2^-32 and 2^32.
int record_scale_log2(const Box3f& box, const std::array<float, 3>& origin) {
  double largest = 0;
  for (int k = 0; k < 3; ++k)
    largest = std::max({largest, std::fabs(double(box.lo[k]) - origin[k]), std::fabs(double(box.hi[k]) - origin[k])});
  if (largest == 0 || (largest >= std::ldexp(1.0, -32) && largest <= std::ldexp(1.0, 32))) return 0;
  return std::ilogb(largest) + 1;
}

// Triangles with an edge shorter than kTinyEdgeUlps ulps of the largest coordinate of its ends.
uint32_t count_tiny_features(const MeshTriangles& tris) {
  uint32_t count = 0;
  for (size_t n = 0; n < tris.size(); ++n) {
    const Triangle t = tris[n];
    bool tiny = false;
    for (int i = 0; i < 3 && !tiny; ++i) {
      const Vec3f& p = t[i];
      const Vec3f& q = t[(i + 1) % 3];
      double length2 = 0, largest = 0;
      for (int k = 0; k < 3; ++k) {
        length2 += (double(q[k]) - p[k]) * (double(q[k]) - p[k]);
        largest = std::max({largest, std::fabs(double(p[k])), std::fabs(double(q[k]))});
      }
      const double ulp = largest > 0 ? std::ldexp(1.0, std::ilogb(largest) - 23) : 0;
      tiny = std::sqrt(length2) < kTinyEdgeUlps * ulp;
    }
    count += tiny;
  }
  return count;
}

}  // namespace

format::TreeData build_tree(const TriangleSoup& soup, const BuildOptions& options,
                            BuildReport* report) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<PhaseUse> phases;
  PhaseClock clock(phases);
  clock.start("prepare");
  check_build_options(options);
  check_soup(soup);
  const std::string& name = soup.source.empty() ? std::string("<in-memory mesh>") : soup.source;
  std::optional<tbb::global_control> thread_limit;
  if (options.threads > 0)
    thread_limit.emplace(tbb::global_control::max_allowed_parallelism, size_t(options.threads));
  // Recorded as run: TBB's arena never has more threads than its default concurrency.
  const int threads = std::min(options.threads > 0 ? options.threads : INT_MAX, tbb::info::default_concurrency());

  // Degenerate triangles: decided exactly, in parallel, kept in face order.
  const size_t faces = soup.triangles.size();
  std::vector<uint8_t> degenerate(faces);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, faces, 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t f = r.begin(); f < r.end(); ++f) {
      const auto& t = soup.triangles[f];
      degenerate[f] = is_degenerate(soup.vertices[t[0]], soup.vertices[t[1]], soup.vertices[t[2]]);
    }
  });
  std::vector<uint32_t> face_ids;  // the faces kept, in face order
  face_ids.reserve(faces);
  for (size_t f = 0; f < faces; ++f)
    if (!degenerate[f]) face_ids.push_back(uint32_t(f));
  std::vector<uint8_t>().swap(degenerate);
  const MeshTriangles tris(soup, face_ids);
  const uint32_t dropped = uint32_t(faces - tris.size());
  if (tris.empty())
    throw InputError(name + ": all " + std::to_string(faces) + " triangles have zero area");

  Box3f box;
  box.lo = box.hi = tris[0][0];
  for (size_t i = 0; i < tris.size(); ++i)
    for (const Vec3f& v : tris[i])
      for (int k = 0; k < 3; ++k) {
        box.lo[k] = std::min(box.lo[k], v[k]);
        box.hi[k] = std::max(box.hi[k], v[k]);
      }

  check_scale_limits(box, name);

  SweepParams params;
  params.cost = {double(options.traversal_cost), double(options.intersection_cost),
                 double(options.empty_bonus)};
  params.max_leaf_size = options.max_leaf_size;
  params.binned_above = options.binned_above;
  if (options.memory_limit > 0 || options.part_refs > 0) {
    const uint64_t held = uint64_t(resident_mib() * 1024.0 * 1024.0);
    params.part_refs = plan_memory(options.memory_limit, held, tris.size(), soup.vertices.size(), options, name).part_refs;
  }
  const int depth_limit = options.max_depth >= 0 ? options.max_depth : default_max_depth(tris.size());
  params.max_depth = std::min(depth_limit, int(format::kMaxTreeDepth));
  params.progress = options.progress;
  clock.start("sweep");
  PartsReport parts;
  std::unique_ptr<TmpNode> root = sweep_build(tris, box, params, &parts);
  clock.start("layout");
  LayoutResult layout = bfs_layout(std::move(root));

  format::TreeData data;
  format::SceneInfo& scene = data.scene;
  for (int k = 0; k < 3; ++k) {
    scene.bounds_min[k] = box.lo[k];
    scene.bounds_max[k] = box.hi[k];
    scene.frame_origin[k] = float(0.5 * (double(box.lo[k]) + double(box.hi[k])));
  }
  const std::array<float, 3> origin = {scene.frame_origin[0], scene.frame_origin[1], scene.frame_origin[2]};
  const int scale_log2 = record_scale_log2(box, origin);
  data.record_scale.scale_log2 = scale_log2;
  const size_t triangle_count = tris.size();
  const std::vector<uint32_t> old_of_new = depth_first_record_order(layout.nodes, layout.leaf_refs, triangle_count);
  if (!options.defer_records) data.triangles.resize(triangle_count);
  std::vector<uint32_t> record_faces(triangle_count);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, triangle_count, 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k < r.end(); ++k) {
      record_faces[k] = tris.face(old_of_new[k]);
      if (options.defer_records) continue;
      const Triangle t = tris[old_of_new[k]];
      data.triangles[k] = make_record(t[0], t[1], t[2], origin, scale_log2);
    }
  });
  if (options.robust) {
    RobustSections robust = robust_sections(soup, record_faces, origin, scale_log2);
    data.robust_records = std::move(robust.records);
    data.vertices = std::move(robust.vertices);
  }
  bool identity = true;
  for (size_t k = 0; k < record_faces.size() && identity; ++k) identity = record_faces[k] == k;
  scene.node_count = uint32_t(layout.nodes.size());
  scene.ref_count = uint32_t(layout.leaf_refs.size());
  scene.triangle_count = uint32_t(triangle_count);
  scene.max_depth = layout.max_depth;
  scene.mesh_face_count = uint32_t(faces);
  data.nodes = std::move(layout.nodes);
  data.leaf_refs = std::move(layout.leaf_refs);
  if (!identity) data.face_ids = std::move(record_faces);  // empty = identity
  if (options.ropes) add_ropes(data);
  clock.start("statistics");

  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  format::BuildInfo& info = data.build_info;
  data.has_build_info = true;
  info.traversal_cost = options.traversal_cost;
  info.intersection_cost = options.intersection_cost;
  info.empty_bonus = options.empty_bonus;
  info.max_leaf_size = options.max_leaf_size;
  info.max_depth_limit = uint32_t(params.max_depth);
  info.threads = options.reproducible ? 0u : uint32_t(threads);
  info.build_seconds = options.reproducible ? 0.0 : seconds;
  format::TreeView view = format::view_of(data);
  if (options.defer_records) view.records_made_apart = triangle_count;
  info.sah_cost = format::compute_stats(view, options.traversal_cost, options.intersection_cost).sah_cost;
  info.dropped_degenerate = dropped;
  info.leaf_count = layout.leaf_count;
  info.empty_leaf_count = layout.empty_leaf_count;
  clock.stop();
  if (report) {
    report->phases = std::move(phases);
    report->tiny_features = count_tiny_features(tris);
    report->input_triangles = uint32_t(faces);
    report->dropped_degenerate = dropped;
    report->seconds = seconds;
    if (parts.parts > 0) {
      report->part_refs = params.part_refs;
      report->parts = parts.parts;
      report->mesh_passes = parts.passes;
      report->largest_part = parts.largest_part;
    }
  }
  return data;
}

}  // namespace kdt::builder
