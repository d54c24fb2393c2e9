#include "format/checks.h"

namespace kdt::format::detail {

bool CheckLog::record(const char* check, const std::string& problem) {
  if (!problem.empty() && strict_) throw FormatError(name_ + ": " + problem);
  results_.push_back({check, problem.empty(), problem});
  return problem.empty();
}

void CheckLog::skip(const char* check, const char* prerequisite) {
  results_.push_back({check, false, std::string("not run: check '") + prerequisite + "' failed"});
}

}  // namespace kdt::format::detail
