// SPDX-License-Identifier: MIT
#pragma once

// Command-line reading shared by the commands: "--name value" and "--name=value" forms,
// positional arguments, strict number parsing, and the usage-error exit code.

#include <cstddef>
#include <string>
#include <vector>

namespace poselod {

constexpr int kExitUsage = 2;

// Prints "poselod: error: MESSAGE (see poselod COMMAND --help)" and returns kExitUsage.
int usage_error(const std::string& command, const std::string& message);

class ArgReader {
 public:
  explicit ArgReader(std::vector<std::string> args) : args_(std::move(args)) {}
  // Next argument; for "--name=value" returns "--name" and keeps the value for value().
  bool next(std::string* arg);
  // The option's value (inline or the following argument); false when there is none.
  bool value(std::string* out);

 private:
  std::vector<std::string> args_;
  size_t pos_ = 0;
  bool has_inline_ = false;
  std::string inline_;
};

bool parse_double(const std::string& s, double* out);  // finite numbers only
bool parse_size(const std::string& s, size_t* out);    // non-negative integers only

}  // namespace poselod
