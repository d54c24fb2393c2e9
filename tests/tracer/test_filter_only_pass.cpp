// The GPU's first robust pass (tracer/core/robust.h's FilterOnlyIntersector, run here on the host
// through the same core): on every ray where it does not give up it must return the exact mode's
// hit bit for bit, since trace_kernel.cu keeps those hits and traces only the others again. Hard
// rays (lines through vertices, probes at shared edges and vertices, axis-parallel ones, a mesh
// far from the origin, random full lines) so that both outcomes occur. On a GPU: both passes
// there give the exact mode's hits bit for bit.
#include <catch2/catch.hpp>

#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "builder/build.h"
#include "edge_probes.h"
#include "sanitized.h"
#include "test_lines.h"
#include "test_meshes.h"
#include "test_rays.h"
#include "trace_helpers.h"
#include "tracer/core/trace.h"
#include "tracer/host_tree.h"
#if defined(KDT_HAVE_CUDA)
#include "tracer/cuda/gpu_error.h"
#include "tracer/cuda/gpu_tracer.h"
#include "tracer/gpus.h"
#endif

using namespace kdt;
using namespace kdt::test;

namespace {

bool same_bits(const tracer::Hit& a, const tracer::Hit& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct PassCounts {
  size_t rays = 0, gave_up = 0, kept = 0, differ = 0;
};

// Both passes on RAYS with query Q: how many rays the first pass gave up, and how many of the
// others differ from the exact mode's hit.
template <tracer::Query Q>
PassCounts compare_passes(const tracer::TreeRef& tree, const std::vector<tracer::Ray>& rays) {
  PassCounts c;
  tracer::with_stack_size(tree.max_depth, [&](auto stack) {
    constexpr int kStack = decltype(stack)::value;
    for (const tracer::Ray& ray : rays) {
      bool gave_up = false;
      const tracer::Hit first = tracer::trace_ray_robust<Q, kStack, false, tracer::FilterOnlyIntersector>(tree, ray, &gave_up);
      const tracer::Hit exact = tracer::trace_ray_robust<Q, kStack, false>(tree, ray);
      ++c.rays;
      if (gave_up) {
        ++c.gave_up;
      } else {
        ++c.kept;
        c.differ += !same_bits(first, exact);
      }
    }
  });
  return c;
}

builder::TriangleSoup translated(builder::TriangleSoup soup, float by) {
  for (auto& v : soup.vertices)
    for (float& x : v) x += by;
  return soup;
}

}  // namespace

TEST_CASE("the robust first pass keeps only the exact mode's hits, and gives up where it must decide exactly",
          "[tracer][robust]") {
  const size_t n = kSanitized ? 1500 : 12000;
  std::ostringstream report;
  for (const std::string name : {"spot.ply", "teapot.ply", "spot.ply moved by 1e5"}) {
    const bool moved = name.find("moved") != std::string::npos;
    const builder::TriangleSoup soup = moved ? translated(load_sample("spot.ply"), 1e5f) : load_sample(name);
    builder::BuildOptions options;
    options.robust = true;
    const auto tree = builder::build_tree(soup, options);
    const tracer::TreeRef ref = tracer::ref_of(format::view_of(tree));
    const std::vector<std::pair<const char*, std::vector<tracer::Ray>>> sets = {
        {"rays from outside", rays_from_outside(tree.scene, n, 7)},
        {"random full lines", random_lines(tree.scene, n, 8)},
        {"lines through vertices", vertex_lines(soup, n, 9)},
        {"edge and vertex probes", edge_probe_rays(soup, tree.scene, n).rays}};
    size_t gave_up_on_hard = 0;
    for (const auto& [kind, rays] : sets) {
      for (const bool any : {false, true}) {
        const PassCounts c = any ? compare_passes<tracer::Query::kAny>(ref, rays)
                                 : compare_passes<tracer::Query::kClosest>(ref, rays);
        report << "\n  " << name << ", " << kind << (any ? ", any hit" : ", closest") << ": " << c.gave_up << " of "
               << c.rays << " given up, " << c.differ << " of the " << c.kept << " kept differ";
        INFO(report.str());
        CHECK(c.differ == 0);
        CHECK(c.kept > 0);
        if (std::string(kind) == "lines through vertices" || std::string(kind) == "edge and vertex probes")
          gave_up_on_hard += c.gave_up;
      }
    }
    INFO(report.str());
    CHECK(gave_up_on_hard > 0);  // rays exactly through vertices need exact decisions
  }
  WARN(report.str());
}

#if defined(KDT_HAVE_CUDA)
TEST_CASE("GPU back ends: robust hits in two passes, bit for bit the exact mode's", "[tracer][robust]") {
  const builder::TriangleSoup soup = load_sample("spot.ply");
  builder::BuildOptions options;
  options.robust = true;
  const auto tree = builder::build_tree(soup, options);
  const format::TreeView view = format::view_of(tree);
  const tracer::TreeRef ref = tracer::ref_of(view);
  std::vector<tracer::Ray> rays = vertex_lines(soup, 3000, 11);
  for (const auto& r : edge_probe_rays(soup, tree.scene, 3000).rays) rays.push_back(r);
  for (const auto& r : rays_from_outside(tree.scene, 3001, 12)) rays.push_back(r);
  if (tracer::visible_gpu_count() == 0) {
    WARN("no GPU visible: only the refusal is checked");
    CHECK_THROWS_AS(tracer::GpuTracer(0, view), tracer::GpuError);
    return;
  }
  for (const auto query : {tracer::Query::kClosest, tracer::Query::kAny}) {
    std::vector<tracer::Hit> exact(rays.size()), gpu(rays.size());
    size_t gave_up = 0;
    tracer::with_stack_size(ref.max_depth, [&](auto stack) {
      constexpr int kStack = decltype(stack)::value;
      for (size_t i = 0; i < rays.size(); ++i) {
        bool g = false;
        if (query == tracer::Query::kClosest) {
          exact[i] = tracer::trace_ray_robust<tracer::Query::kClosest, kStack, false>(ref, rays[i]);
          (void)tracer::trace_ray_robust<tracer::Query::kClosest, kStack, false, tracer::FilterOnlyIntersector>(ref, rays[i], &g);
        } else {
          exact[i] = tracer::trace_ray_robust<tracer::Query::kAny, kStack, false>(ref, rays[i]);
          (void)tracer::trace_ray_robust<tracer::Query::kAny, kStack, false, tracer::FilterOnlyIntersector>(ref, rays[i], &g);
        }
        gave_up += g;
      }
    });
    CHECK(gave_up > 0);  // the second pass has work
    tracer::GpuTracer card(0, view);
    card.trace(rays, gpu, query, nullptr, true);
    size_t differ = 0;
    for (size_t i = 0; i < rays.size(); ++i) differ += !same_bits(gpu[i], exact[i]);
    INFO(gave_up << " of " << rays.size() << " rays for the second pass");
    CHECK(differ == 0);
  }
}
#endif
