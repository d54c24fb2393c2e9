// Where a build's time and memory went: each phase's wall time, the process's peak resident memory
// so far and its resident memory when the phase ended (kdbuild's summary; issue 20's question of
// which phase sets the peak).
#pragma once

#include <chrono>
#include <string>
#include <vector>

namespace kdt::builder {

struct PhaseUse {
  std::string name;
  double seconds = 0;
  double peak_mib = 0;  // the process's peak resident memory at the phase's end (it never falls)
  double held_mib = 0;  // resident memory at the phase's end
};

// The process's peak resident memory so far and its resident memory now, in MiB (Linux: getrusage
// and /proc/self/statm; 0 where unknown).
double peak_resident_mib();
double resident_mib();

// Appends one PhaseUse per phase to PHASES: start("name") ends the running phase (if any) and
// starts the next; stop() ends the running one.
class PhaseClock {
 public:
  explicit PhaseClock(std::vector<PhaseUse>& phases) : phases_(phases) {}
  void start(std::string name);
  void stop();  // ends the running phase

 private:
  std::vector<PhaseUse>& phases_;
  std::string running_;
  std::chrono::steady_clock::time_point since_;
};

// The phases as a table for stderr, one line each, and the phase where the peak was first reached.
std::string phase_table(const std::vector<PhaseUse>& phases);

}  // namespace kdt::builder
