// SPDX-License-Identifier: MIT
#pragma once

// Progress lines on stderr for long phases. On a terminal the line updates in place; otherwise a
// line is printed every 25%. Silent with `quiet`.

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
  bool quiet_, tty_;
  std::string context_, phase_;
  int last_step_ = -1;
  bool open_line_ = false;
};

}  // namespace poselod
