// What a ray/triangle test reports, whatever the test (Plücker today; Möller-Trumbore, Woop's
// watertight test or an exact mode later): the traversal and the queries see only this.
#pragma once

#include <cstdint>

namespace kdt::tracer {

struct Candidate {
  float t;          // distance in units of the ray direction
  float u, v;       // barycentric weights of the triangle's second and third vertex
  uint32_t record;  // triangle record index (not yet the mesh face id)
  float t_error = 0.0f;  // a bound on |t - the exact distance| (robust mode; 0: not known)
};

}  // namespace kdt::tracer
