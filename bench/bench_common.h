// SPDX-License-Identifier: MIT
#pragma once

// What every benchmark here reports the same way: median, min and max of the timed runs (the
// warm-up run left out by the caller), and the machine they ran on.

#include <algorithm>
#include <chrono>
#include <fstream>
#include <string>
#include <vector>

namespace poselod {
namespace bench {

using Clock = std::chrono::steady_clock;
inline double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

struct Timing {
  double median = 0, min = 0, max = 0;
};

inline Timing summarize(std::vector<double> v) {
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v.front(), v.back()};
}

// The CPU model name from /proc/cpuinfo, or "unknown".
inline std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.compare(0, 10, "model name") == 0) {
      const size_t colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(line.find_first_not_of(" \t", colon + 1));
    }
  return "unknown";
}

}  // namespace bench
}  // namespace poselod
