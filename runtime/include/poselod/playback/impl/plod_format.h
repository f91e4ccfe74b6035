// SPDX-License-Identifier: MIT
#pragma once

// Constants of the .plod format (runtime/docs/plod_format.md) shared by the writer (offline) and
// PlodDecoder. Not for engine code: the decoder's API is all an engine needs.

#include <cstdint>

namespace poselod {

constexpr uint32_t kPlodHeaderBytes = 48;       // magic, version, flags, counts, total size, CRC
constexpr uint32_t kPlodChunkHeaderBytes = 16;  // type, mesh, payload bytes, payload CRC

enum class PlodChunk : uint32_t { kSkins = 1, kMesh = 2, kLevels = 3, kBase = 4, kSplits = 5, kEnd = 6 };

}  // namespace poselod
