// SPDX-License-Identifier: MIT
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <stdexcept>
#include <string>

#include "poselod/base/assert.h"

namespace {

void throwing_handler(const char* condition, const char* message, const char* file, int line) {
  throw std::logic_error(std::string(message) + " (" + condition + ") at " + file + ":" + std::to_string(line));
}

}  // namespace

int main(int argc, char** argv) {
  poselod::set_assert_handler(&throwing_handler);
  return Catch::Session().run(argc, argv);
}
