// SPDX-License-Identifier: MIT
#include "poselod/base/assert.h"

#include <cstdio>
#include <cstdlib>

namespace poselod {
namespace {

void default_handler(const char* condition, const char* message, const char* file, int line) {
  std::fprintf(stderr, "poselod: assertion failed: %s (%s) at %s:%d\n", message, condition, file, line);
  std::abort();
}

AssertHandler g_handler = &default_handler;

}  // namespace

AssertHandler set_assert_handler(AssertHandler handler) {
  AssertHandler previous = g_handler;
  g_handler = handler ? handler : &default_handler;
  return previous;
}

void assert_failed(const char* condition, const char* message, const char* file, int line) {
  g_handler(condition, message, file, line);
  std::abort();  // a handler that returns is treated as fatal
}

}  // namespace poselod
