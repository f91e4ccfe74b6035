// SPDX-License-Identifier: MIT
#pragma once

// Progress lines on stderr for long phases: the phase, its fraction done and, once it has run
// for a second and 5%, an estimate of the time it has left (from its rate so far). On a terminal
// the line updates in place; otherwise a line is printed every 25%. Silent with `quiet`.

#include <chrono>
#include <string>

namespace poselod {

class Progress {
 public:
  explicit Progress(bool quiet);
  void set_context(const std::string& context) { context_ = context; }
  void update(const char* phase, double fraction);
  void message(const std::string& line);  // a whole line (ends any in-place line first)

  // Adapter for ProgressFn (user = Progress*).
  static void callback(void* user, const char* phase, double fraction);

 private:
  std::string remaining(double fraction) const;  // ", about N s left", or "" when too early

  bool quiet_, tty_;
  std::chrono::steady_clock::time_point phase_start_ = std::chrono::steady_clock::now();
  std::string context_, phase_;
  int last_step_ = -1;
  bool open_line_ = false;
};

}  // namespace poselod
