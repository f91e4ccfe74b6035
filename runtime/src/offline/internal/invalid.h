// SPDX-License-Identifier: MIT
#pragma once

// The offline layer's way of failing a validate(): store the message (when asked for) and return
// kInvalidArgument.

#include <string>

#include "poselod/base/status.h"

namespace poselod {
namespace internal {

inline Status invalid(std::string* out_message, std::string message) {
  if (out_message) *out_message = std::move(message);
  return Status::kInvalidArgument;
}

}  // namespace internal
}  // namespace poselod
