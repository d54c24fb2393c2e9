// rope_walk MESH...: the rope traversal (tracer/core/traverse_ropes.h) against the stack traversal
// on the benchmark ray sets (spec/RAYS.md) of each mesh, one thread, the scalar core on the file's
// nodes: time per set, rays that fell back to the stack, leaves entered per ray, and whether the
// hits are the same. Prints a table; no assertions (tests/tracer/test_traverse_ropes.cpp checks).
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bench/benchmark_sets.h"
#include "tracer/core/ray_counters.h"
#include "tracer/core/trace.h"
#include "tracer/core/trace_ropes.h"

using namespace kdt;
using namespace kdt::tracer;

namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

template <Query Q>
void row(const char* mesh, const char* set, const TreeRef& ref, const std::vector<Ray>& rays) {
  std::vector<Hit> stack(rays.size()), ropes(rays.size());
  const auto t0 = std::chrono::steady_clock::now();
  with_stack_size(ref.max_depth, [&](auto k) {
    for (size_t i = 0; i < rays.size(); ++i) stack[i] = trace_ray<Q, decltype(k)::value, false>(ref, rays[i]);
  });
  const double stack_ms = ms_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  RayCounters total;
  with_stack_size(ref.max_depth, [&](auto k) {
    NoCounters none;
    for (size_t i = 0; i < rays.size(); ++i) ropes[i] = trace_ray_ropes<Q, decltype(k)::value, false>(ref, rays[i], none);
  });
  const double ropes_ms = ms_since(t1);
  with_stack_size(ref.max_depth, [&](auto k) {
    for (const Ray& r : rays) {
      RayCounters c;
      (void)trace_ray_ropes<Q, decltype(k)::value, false>(ref, r, c);
      total.fallbacks += c.fallbacks;
      total.leaves += c.leaves;
      total.steps += c.steps;
    }
  });
  size_t differing = 0;
  for (size_t i = 0; i < rays.size(); ++i) differing += std::memcmp(&stack[i], &ropes[i], sizeof(Hit)) != 0;
  const double n = double(rays.size());
  std::printf("| %s | %s | %s | %zu | %.1f | %.1f | %.2f | %.3f%% | %.2f | %.2f | %zu |\n", mesh, set,
              Q == Query::kClosest ? "closest" : "any", rays.size(), stack_ms, ropes_ms, stack_ms / ropes_ms,
              100.0 * total.fallbacks / n, total.leaves / n, total.steps / n, differing);
}

}  // namespace

int main(int argc, char** argv) {
  builder::BuildOptions options;
  options.ropes = true;
  return bench::for_each_benchmark_set(
      argc, argv, "rope_walk",
      "| mesh | set | query | rays | stack ms | ropes ms | speed-up | fallbacks | leaves/ray (ropes) | "
      "descent steps/ray (ropes) | differing |\n|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
      options, [](const char* mesh, const char* set, const TreeRef& ref, const std::vector<Ray>& rays) {
        row<Query::kClosest>(mesh, set, ref, rays);
        row<Query::kAny>(mesh, set, ref, rays);
      });
}
