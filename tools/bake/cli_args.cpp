// SPDX-License-Identifier: MIT
#include "cli_args.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace poselod {

int usage_error(const std::string& command, const std::string& message) {
  std::fprintf(stderr, "poselod: error: %s (see poselod %s--help)\n", message.c_str(),
               command.empty() ? "" : (command + " ").c_str());
  return kExitUsage;
}

bool ArgReader::next(std::string* arg) {
  if (pos_ >= args_.size()) return false;
  *arg = args_[pos_++];
  has_inline_ = false;
  if (arg->rfind("--", 0) == 0) {
    const size_t eq = arg->find('=');
    if (eq != std::string::npos) {
      inline_ = arg->substr(eq + 1);
      *arg = arg->substr(0, eq);
      has_inline_ = true;
    }
  }
  return true;
}

bool ArgReader::value(std::string* out) {
  if (has_inline_) {
    *out = inline_;
    has_inline_ = false;
    return true;
  }
  if (pos_ >= args_.size()) return false;
  *out = args_[pos_++];
  return true;
}

bool parse_double(const std::string& s, double* out) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool parse_size(const std::string& s, size_t* out) {
  if (s.empty() || s[0] == '-' || s[0] == '+') return false;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
  if (*end != '\0') return false;
  *out = size_t(v);
  return true;
}

}  // namespace poselod
