// Small helpers shared by the tracer tests.
#pragma once

#include <vector>

#include <catch2/catch.hpp>

#include "format/kdt_file.h"
#include "reference.h"
#include "tracer/camera.h"
#include "tracer/cpu/cpu_tracer.h"

namespace kdt::test {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif

inline std::vector<tracer::Hit> trace(const format::TreeData& tree, const std::vector<tracer::Ray>& rays,
                                      tracer::Query query = tracer::Query::kClosest) {
  std::vector<tracer::Hit> hits(rays.size());
  tracer::trace_cpu(tracer::ref_of(format::view_of(tree)), rays, hits, query, 0);
  return hits;
}

// Traces RAYS and requires agreement with the reference: no failure, and at least MIN_SAME of the
// clear rays (no reference hit grazing an edge) with the reference's own answer.
inline Agreement check_against_reference(const builder::TriangleSoup& soup, const format::TreeData& tree,
                                         const std::vector<tracer::Ray>& rays, bool occlusion,
                                         double min_same = 0.999) {
  const auto hits = trace(tree, rays, occlusion ? tracer::Query::kAny : tracer::Query::kClosest);
  const Agreement a = compare_to_reference(soup, tracer::scene_diagonal(tree.scene), rays, hits, occlusion);
  std::string report = a.summary();
  for (const auto& e : a.examples) report += "\n  failure: " + e;
  for (const auto& e : a.tolerated_examples) report += "\n  tolerated: " + e;
  INFO(report);
  CHECK(a.failures == 0);
  CHECK(a.clear_same_fraction() >= min_same);
  CHECK(a.max_distance_error <= kDistanceTol);
  WARN(a.summary());
  return a;
}

}  // namespace kdt::test
