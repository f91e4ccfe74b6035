// SPDX-License-Identifier: MIT
#include "progress.h"

#include <unistd.h>

#include <cstdio>
#include <string>

namespace poselod {

Progress::Progress(bool quiet) : quiet_(quiet), tty_(isatty(2) != 0) {}

std::string Progress::remaining(double fraction) const {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - phase_start_).count();
  // Only once the phase has run long enough for its rate to mean something.
  if (fraction < 0.05 || fraction >= 1.0 || elapsed < 1.0) return std::string();
  const double left = elapsed * (1.0 - fraction) / fraction;
  char out[48];
  if (left >= 90.0)
    std::snprintf(out, sizeof(out), ", about %d min %02d s left", int(left) / 60, int(left) % 60);
  else
    std::snprintf(out, sizeof(out), ", about %d s left", int(left + 0.5));
  return out;
}

void Progress::update(const char* phase, double fraction) {
  if (quiet_) return;
  if (phase_ != phase) {
    phase_ = phase;
    last_step_ = -1;
    phase_start_ = std::chrono::steady_clock::now();
  }
  const int percent = int(fraction * 100.0 + 0.5);
  const int step = tty_ ? percent : percent / 25;
  if (step == last_step_) return;
  last_step_ = step;
  const std::string left = remaining(fraction);
  if (tty_) {
    // Padded so that a shorter line overwrites the whole of a longer one.
    std::fprintf(stderr, "\rposelod: %s%s %3d%%%-26s", context_.c_str(), phase, percent, left.c_str());
    open_line_ = percent < 100;
    if (!open_line_) std::fputc('\n', stderr);
  } else {
    std::fprintf(stderr, "poselod: %s%s %d%%%s\n", context_.c_str(), phase, percent, left.c_str());
  }
  std::fflush(stderr);
}

void Progress::message(const std::string& line) {
  if (quiet_) return;
  if (open_line_) std::fputc('\n', stderr);
  open_line_ = false;
  std::fprintf(stderr, "poselod: %s\n", line.c_str());
}

void Progress::callback(void* user, const char* phase, double fraction) {
  static_cast<Progress*>(user)->update(phase, fraction);
}

}  // namespace poselod
