// SPDX-License-Identifier: MIT
#pragma once

// The fuzzers' view of a `.plod` stream: in version 2 every chunk payload but END's is its size
// and a zstd frame (runtime/docs/plod_format.md), so a byte mutated inside a frame almost never
// reaches the decoder's parsers. The fuzz corpus therefore holds streams in "raw form": the same
// header and chunks with each payload uncompressed (not a valid stream). to_raw_form turns a
// written stream into it (make_plod_seeds); from_raw_form compresses every payload of a raw-form
// input back, then fixes the sizes and checksums, so that any mutation of the raw form becomes a
// stream whose framing is valid and whose payloads hold the mutated bytes (the fuzz target).
// Both walk the 16-byte chunk headers {type, mesh, payload_bytes, payload_crc} as far as the
// input holds them; bytes after the last whole chunk are kept as they are.

#include <zstd.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "poselod/playback/impl/crc32.h"

namespace poselod {
namespace fuzz {

inline uint32_t load_le32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
inline void store_le32(uint8_t* p, uint32_t v) {
  for (int k = 0; k < 4; ++k) p[k] = uint8_t(v >> (8 * k));
}

// Rewrites every chunk's payload with `convert` (payload bytes -> new payload, false: keep it),
// then the header's largest chunk, largest raw chunk, total size, reserved words (0) and checksum.
template <class Convert>
std::vector<uint8_t> rewrite_payloads(const uint8_t* data, size_t size, Convert convert) {
  if (size < 48) return std::vector<uint8_t>(data, data + size);
  std::vector<uint8_t> out(data, data + 48);
  uint32_t max_stored = 0, max_raw = 0;
  size_t at = 48;
  std::vector<uint8_t> payload;
  while (size - at >= 16) {
    const uint64_t n = load_le32(data + at + 8);
    if (n > size - at - 16) break;
    const uint8_t* p = data + at + 16;
    const uint32_t type = load_le32(data + at);
    payload.clear();
    uint32_t raw = 0;
    if (!convert(type, p, size_t(n), &payload, &raw)) payload.assign(p, p + n), raw = uint32_t(n);
    uint8_t h[16];
    std::memcpy(h, data + at, 16);
    store_le32(h + 8, uint32_t(payload.size()));
    store_le32(h + 12, crc32(payload.data(), payload.size()));
    out.insert(out.end(), h, h + 16);
    out.insert(out.end(), payload.begin(), payload.end());
    while (out.size() % 4) out.push_back(0);
    if (payload.size() > max_stored) max_stored = uint32_t(payload.size());
    if (raw > max_raw) max_raw = raw;
    at += 16 + ((n + 3) & ~uint64_t(3));
    if (at > size) break;
  }
  if (at < size) out.insert(out.end(), data + at, data + size);
  store_le32(&out[24], max_stored);
  store_le32(&out[28], uint32_t(out.size()));
  store_le32(&out[32], max_raw);
  store_le32(&out[36], 0);  // reserved (the fuzz target seeds its piece sizes from the input's)
  store_le32(&out[40], 0);
  store_le32(&out[44], crc32(out.data(), 44));
  return out;
}

// A written stream to raw form: each payload that is a size and a frame of that size, decompressed.
inline std::vector<uint8_t> to_raw_form(const std::vector<uint8_t>& stream) {
  return rewrite_payloads(stream.data(), stream.size(),
                          [](uint32_t, const uint8_t* p, size_t n, std::vector<uint8_t>* out, uint32_t* raw) {
                            if (n < 4) return false;
                            const uint32_t size = load_le32(p);
                            if (ZSTD_getFrameContentSize(p + 4, n - 4) != size) return false;
                            out->resize(size);
                            const size_t got = ZSTD_decompress(out->data(), size, p + 4, n - 4);
                            if (ZSTD_isError(got) || got != size) return false;
                            *raw = size;
                            return true;
                          });
}

// Raw form to a stream: every payload but END's (type 6) becomes its size and a zstd frame
// (level 1: the fuzzer calls this on every input).
inline std::vector<uint8_t> from_raw_form(const uint8_t* data, size_t size) {
  return rewrite_payloads(data, size, [](uint32_t type, const uint8_t* p, size_t n, std::vector<uint8_t>* out, uint32_t* raw) {
    if (type == 6) return false;
    out->resize(4 + ZSTD_compressBound(n));
    const size_t z = ZSTD_compress(out->data() + 4, out->size() - 4, p, n, 1);
    if (ZSTD_isError(z)) return false;
    store_le32(out->data(), uint32_t(n));
    out->resize(4 + z);
    *raw = uint32_t(n);
    return true;
  });
}

}  // namespace fuzz
}  // namespace poselod
