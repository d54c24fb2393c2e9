// The GPU's first robust pass (tracer/core/robust.h's FilterOnlyIntersector, run here on the host
// through the same core): on every ray where it does not give up it must return the exact mode's
// hit bit for bit, since trace_kernel.cu keeps those hits and traces only the others again. Hard
// rays (lines through vertices, probes at shared edges and vertices, axis-parallel ones, a mesh
// far from the origin, random full lines) so that both outcomes occur.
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
