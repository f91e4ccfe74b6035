// SPDX-License-Identifier: MIT
#pragma once

// Stream padding. Every SoA float stream that a hot loop walks holds padded_count(n) elements,
// so loops run in whole SIMD widths without a remainder branch; the padding holds harmless values
// (zero weight, a copy of the last element) written by whoever fills the stream.

#include <cstddef>

#if defined(__GNUC__) || defined(__clang__)
#define POSELOD_RESTRICT __restrict__
#else
#define POSELOD_RESTRICT
#endif

// Before a loop whose iterations are independent (each writes only its own elements): lets the
// compiler vectorize it without run-time alias checks, which it gives up on past a few streams.
#if defined(__clang__)
#define POSELOD_INDEPENDENT_ITERATIONS _Pragma("clang loop vectorize(assume_safety)")
#elif defined(__GNUC__)
#define POSELOD_INDEPENDENT_ITERATIONS _Pragma("GCC ivdep")
#else
#define POSELOD_INDEPENDENT_ITERATIONS
#endif

namespace poselod {

// Floats per 64-byte cache line: the widest vector the build may use (AVX-512).
constexpr size_t kSimdWidth = 16;

constexpr size_t padded_count(size_t n) { return (n + kSimdWidth - 1) / kSimdWidth * kSimdWidth; }

}  // namespace poselod
