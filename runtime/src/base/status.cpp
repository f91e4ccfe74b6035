// SPDX-License-Identifier: MIT
#include "poselod/base/status.h"

namespace poselod {

const char* to_string(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kInvalidArgument: return "invalid argument";
    case Status::kOutOfMemory: return "out of memory";
    case Status::kCorruptData: return "corrupt data";
    case Status::kUnsupportedVersion: return "unsupported version";
  }
  return "unknown status";
}

}  // namespace poselod
