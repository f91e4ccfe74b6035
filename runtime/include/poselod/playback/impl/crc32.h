// SPDX-License-Identifier: MIT
#pragma once

// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320; the zlib/PNG one), for stream chunks.

#include <cstddef>
#include <cstdint>

namespace poselod {

// The CRC of `size` bytes at `data`, continuing `crc` (the CRC of the bytes before them; 0 to
// start). Null `data` is read as no bytes, whatever `size`: the result is `crc`.
uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc = 0);

}  // namespace poselod
