// check_build_options: the costs of the SAH model, refused before any work.
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "builder/build.h"

namespace kdt::builder {
namespace {

std::string text_of(float x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", double(x));
  return buf;
}

void require(bool ok, const char* field, const char* wanted, float value) {
  if (!ok) throw std::invalid_argument(std::string("BuildOptions::") + field + " must be " + wanted + ", got " + text_of(value));
}

}  // namespace

void check_build_options(const BuildOptions& o) {
  require(std::isfinite(o.traversal_cost) && o.traversal_cost > 0, "traversal_cost", "a positive number", o.traversal_cost);
  require(std::isfinite(o.intersection_cost) && o.intersection_cost > 0, "intersection_cost", "a positive number",
          o.intersection_cost);
  require(o.empty_bonus >= 0 && o.empty_bonus <= 1, "empty_bonus", "a number from 0 to 1", o.empty_bonus);
  if ((o.memory_limit > 0 || o.part_refs > 0) && o.binned_above == 0)
    throw std::invalid_argument("BuildOptions::memory_limit and ::part_refs need the binned top levels (binned_above > 0)");
}

}  // namespace kdt::builder
