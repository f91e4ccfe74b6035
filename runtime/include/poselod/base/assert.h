// SPDX-License-Identifier: MIT
#pragma once

// POSELOD_ASSERT catches bugs in our code or the caller's (a broken precondition after validate()
// passed). It is active in Debug builds and when POSELOD_ENABLE_ASSERTS is defined, and compiled out
// otherwise. Bad input is never asserted: it is a Status.
//
// The handler is process-wide; tests install one that throws so REQUIRE_THROWS can check
// preconditions. The default handler prints the message and aborts.

namespace poselod {

using AssertHandler = void (*)(const char* condition, const char* message, const char* file, int line);

// Returns the previous handler. Not thread-safe: set it once at start-up.
AssertHandler set_assert_handler(AssertHandler handler);
[[noreturn]] void assert_failed(const char* condition, const char* message, const char* file, int line);

}  // namespace poselod

#if !defined(NDEBUG) || defined(POSELOD_ENABLE_ASSERTS)
#define POSELOD_ASSERT(cond, msg)                                        \
  do {                                                                   \
    if (!(cond)) ::poselod::assert_failed(#cond, msg, __FILE__, __LINE__); \
  } while (0)
#else
#define POSELOD_ASSERT(cond, msg) \
  do {                            \
  } while (0)
#endif
