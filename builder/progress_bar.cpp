#include "builder/progress_bar.h"

#include <cstdio>

namespace kdt::builder {

ProgressBar::ProgressBar(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled), start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() {
  if (drawn_) std::fprintf(stderr, "\r\033[K");
}

void ProgressBar::update(double fraction) {
  if (!enabled_) return;
  std::lock_guard lock(mutex_);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (elapsed < 1.0) return;
  constexpr int kWidth = 30;
  const int filled = int(fraction * kWidth);
  char bar[kWidth + 1];
  for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
  bar[kWidth] = '\0';
  if (fraction > 0.02) {
    const double left = elapsed * (1.0 - fraction) / fraction;
    std::fprintf(stderr, "\r%s [%s] %3.0f%%  %.0f s, about %.0f s left\033[K", label_.c_str(), bar,
                 100.0 * fraction, elapsed, left);
  } else {
    std::fprintf(stderr, "\r%s [%s] %3.0f%%  %.0f s\033[K", label_.c_str(), bar, 100.0 * fraction, elapsed);
  }
  std::fflush(stderr);
  drawn_ = true;
}

}  // namespace kdt::builder
