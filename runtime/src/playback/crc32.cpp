// SPDX-License-Identifier: MIT
#include "poselod/playback/impl/crc32.h"

namespace poselod {
namespace {

// Slicing-by-8 tables: t[0] is the classic byte table, t[k][i] the CRC of byte i followed by k
// zero bytes, so eight input bytes are folded in per step.
struct Tables {
  uint32_t t[8][256];
  constexpr Tables() : t() {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[0][i] = c;
    }
    for (uint32_t i = 0; i < 256; ++i)
      for (int k = 1; k < 8; ++k) t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xffu];
  }
};

constexpr Tables kTables;

}  // namespace

uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc) {
  if (data == nullptr) return crc;
  const auto& t = kTables.t;
  crc = ~crc;
  for (; size >= 8; size -= 8, data += 8) {
    const uint32_t lo = crc ^ (uint32_t(data[0]) | uint32_t(data[1]) << 8 | uint32_t(data[2]) << 16 | uint32_t(data[3]) << 24);
    const uint32_t hi = uint32_t(data[4]) | uint32_t(data[5]) << 8 | uint32_t(data[6]) << 16 | uint32_t(data[7]) << 24;
    crc = t[7][lo & 0xff] ^ t[6][(lo >> 8) & 0xff] ^ t[5][(lo >> 16) & 0xff] ^ t[4][lo >> 24] ^ t[3][hi & 0xff] ^
          t[2][(hi >> 8) & 0xff] ^ t[1][(hi >> 16) & 0xff] ^ t[0][hi >> 24];
  }
  for (; size > 0; --size, ++data) crc = t[0][(crc ^ *data) & 0xffu] ^ (crc >> 8);
  return ~crc;
}

}  // namespace poselod
