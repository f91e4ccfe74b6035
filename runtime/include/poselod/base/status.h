// SPDX-License-Identifier: MIT
#pragma once

// Result codes of every job and validator. The runtime never throws: bad input the caller
// could not easily check is reported as a Status, bugs are caught by POSELOD_ASSERT.

#include <cstdint>

namespace poselod {

enum class [[nodiscard]] Status : uint8_t {
  kOk = 0,
  kInvalidArgument = 1,    // sizes disagree, indices out of range, non-finite values, ...
  kOutOfMemory = 2,        // an allocation or a size computation would not fit
  kCorruptData = 3,        // serialized bytes that do not describe a valid object
  kUnsupportedVersion = 4, // serialized bytes of a version this build cannot read
};

// Static string for messages; never null.
const char* to_string(Status status);

}  // namespace poselod
