// The CPU's 16-lane AVX-512 kernel against the scalar core, bit for bit: real meshes with their
// default trees, rays from outside and inside, occlusion, every stack size the kernel is built
// for, ray counts that leave lanes idle at the end. (Every reference test also runs both kernels,
// tests/tracer/trace_helpers.h; this one adds what those do not vary.)
#include <catch2/catch.hpp>

#include <vector>

#include "builder/build.h"
#include "test_meshes.h"
#include "test_rays.h"
#include "trace_helpers.h"
#include "tracer/cpu/avx512_tracer.h"

using namespace kdt;
using namespace kdt::test;

namespace {

std::vector<tracer::Hit> run(const tracer::TreeRef& ref, const std::vector<tracer::Ray>& rays, tracer::Query q,
                             tracer::CpuKernel kernel, int threads) {
  std::vector<tracer::Hit> hits(rays.size());
  tracer::trace_cpu(ref, rays, hits, q, threads, kernel);
  return hits;
}

}  // namespace

TEST_CASE("AVX-512 lanes give the scalar core's hits bit for bit", "[tracer][avx512]") {
  if (!tracer::avx512_kernel_available()) {
    WARN("this CPU has no AVX-512: the 16-lane kernel is not tested here");
    CHECK_THROWS_AS(tracer::resolve_cpu_kernel(tracer::CpuKernel::kAvx512), std::runtime_error);
    CHECK(tracer::resolve_cpu_kernel(tracer::CpuKernel::kAuto) == tracer::CpuKernel::kScalar);
    CHECK(tracer::resolve_cpu_kernel(tracer::CpuKernel::kAdaptive) == tracer::CpuKernel::kScalar);
    return;
  }
  CHECK(tracer::resolve_cpu_kernel(tracer::CpuKernel::kAuto) == tracer::CpuKernel::kAdaptive);
  const size_t n = kSanitized ? 3000 : 20000;
  for (const char* name : {"bunny_res4.ply", "spot.ply", "teapot.ply"}) {
    SECTION(name) {
      const auto soup = builder::load_mesh(mesh_path(name));
      const auto tree = builder::build_tree(soup, {});
      tracer::TreeRef ref = tracer::ref_of(format::view_of(tree));
      REQUIRE(tracer::leaves_disjoint(ref));
      const tracer::LeafBlocks leaf_blocks = tracer::make_leaf_blocks(ref);
      for (uint32_t depth : {ref.max_depth, 40u, 100u, 200u}) {  // stacks of 32, 64, 128, 256
        ref.max_depth = depth;  // a larger stack than the tree needs changes nothing
        for (const auto& rays : {rays_from_outside(tree.scene, n, 31), rays_from_inside(tree.scene, n, 32),
                                 rays_from_outside(tree.scene, 37, 33)}) {  // 37: lanes idle at the end
          for (const auto q : {tracer::Query::kClosest, tracer::Query::kAny}) {
            const auto scalar = run(ref, rays, q, tracer::CpuKernel::kScalar, 1);
            INFO(name << ", stack for depth " << depth << ", " << rays.size() << " rays, query " << int(q));
            CHECK(differing_hits(scalar, run(ref, rays, q, tracer::CpuKernel::kAvx512, 1)) == 0);
            CHECK(differing_hits(scalar, run(ref, rays, q, tracer::CpuKernel::kAvx512, 2)) == 0);
            for (const auto wait : {tracer::LeafWait::kOff, tracer::LeafWait::kOn}) {  // both leaf paths
              for (const tracer::LeafBlocks* blocks : {static_cast<const tracer::LeafBlocks*>(nullptr), &leaf_blocks}) {
                INFO("leaf wait " << int(wait) << ", leaf blocks " << (blocks ? "on" : "off"));
                std::vector<tracer::Hit> hits(rays.size());
                tracer::trace_range_avx512(ref, rays.data(), hits.data(), rays.size(), q, wait, blocks);
                CHECK(differing_hits(scalar, hits) == 0);
              }
            }
          }
        }
      }
    }
  }
}

TEST_CASE("the adaptive CPU kernel gives the scalar core's hits, probes included", "[tracer][avx512]") {
  if (!tracer::avx512_kernel_available()) return;  // adaptive is then the scalar kernel (checked above)
  const auto soup = builder::load_mesh(mesh_path("teapot.ply"));
  const auto tree = builder::build_tree(soup, {});
  const tracer::TreeRef ref = tracer::ref_of(format::view_of(tree));
  // Three full chunks and a partial one per thread count: each thread's first full chunk is split
  // between the two kernels (its probe), whichever it then keeps.
  for (const auto& rays : {rays_from_outside(tree.scene, 3 * 4096 + 37, 41), rays_from_inside(tree.scene, 3 * 4096 + 37, 42)}) {
    for (const auto q : {tracer::Query::kClosest, tracer::Query::kAny}) {
      const auto scalar = run(ref, rays, q, tracer::CpuKernel::kScalar, 1);
      for (const int threads : {1, 2}) {
        INFO(rays.size() << " rays, query " << int(q) << ", " << threads << " threads");
        CHECK(differing_hits(scalar, run(ref, rays, q, tracer::CpuKernel::kAdaptive, threads)) == 0);
      }
    }
  }
}
