// builder/phase_use.h.
#include "builder/phase_use.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>

namespace kdt::builder {

double peak_resident_mib() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  return double(usage.ru_maxrss) / 1024.0;  // KiB on Linux
}

double resident_mib() {
  std::ifstream statm("/proc/self/statm");
  long long size = 0, resident = 0;
  if (!(statm >> size >> resident)) return 0;
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

void PhaseClock::start(std::string name) {
  stop();
  running_ = std::move(name);
  since_ = std::chrono::steady_clock::now();
}

void PhaseClock::stop() {
  if (running_.empty()) return;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - since_).count();
  phases_.push_back({running_, seconds, peak_resident_mib(), resident_mib()});
  running_.clear();
}

std::string phase_table(const std::vector<PhaseUse>& phases) {
  std::string out = "  phase          seconds   peak MiB so far   held MiB after\n";
  double total = 0;
  const PhaseUse* peak = nullptr;
  for (const PhaseUse& p : phases) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-12s %9.3f %17.0f %16.0f\n", p.name.c_str(), p.seconds, p.peak_mib, p.held_mib);
    out += line;
    total += p.seconds;
    if (!peak || std::round(p.peak_mib) > std::round(peak->peak_mib)) peak = &p;  // as printed
  }
  char line[200];
  std::snprintf(line, sizeof line, "  %-12s %9.3f   (the peak, %.0f MiB, was reached during %s)\n", "total", total,
                peak ? peak->peak_mib : 0.0, peak ? peak->name.c_str() : "-");
  return out + line;
}

}  // namespace kdt::builder
