// A progress bar with an estimate of the time left, on stderr, for long builds.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

namespace kdt::builder {

// Shows nothing during the first second, and nothing at all when disabled (stderr is not a
// terminal, or --quiet). update() may be called from any thread.
class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled);
  ~ProgressBar();  // clears the line if anything was drawn
  void update(double fraction);

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
};

}  // namespace kdt::builder
