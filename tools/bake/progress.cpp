// SPDX-License-Identifier: MIT
#include "progress.h"

#include <unistd.h>

#include <cstdio>

namespace poselod {

Progress::Progress(bool quiet) : quiet_(quiet), tty_(isatty(2) != 0) {}

void Progress::update(const char* phase, double fraction) {
  if (quiet_) return;
  if (phase_ != phase) {
    phase_ = phase;
    last_step_ = -1;
  }
  const int percent = int(fraction * 100.0 + 0.5);
  const int step = tty_ ? percent : percent / 25;
  if (step == last_step_) return;
  last_step_ = step;
  if (tty_) {
    std::fprintf(stderr, "\rposelod: %s%s %3d%%", context_.c_str(), phase, percent);
    open_line_ = percent < 100;
    if (!open_line_) std::fputc('\n', stderr);
  } else {
    std::fprintf(stderr, "poselod: %s%s %d%%\n", context_.c_str(), phase, percent);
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
