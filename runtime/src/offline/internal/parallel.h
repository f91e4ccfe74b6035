// SPDX-License-Identifier: MIT
#pragma once

// The only place that includes oneTBB. Work is split into fixed blocks whose boundaries never
// depend on the thread count, so every block writes the same disjoint outputs in any schedule and
// results are bit-identical for 1 or N threads. Jobs run inside whatever tbb::task_arena the
// caller is in. With POSELOD_SERIAL the blocks run in order on the calling thread.

#include <cstddef>

#ifndef POSELOD_SERIAL
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#endif

namespace poselod {
namespace internal {

// Grain sizes, tuned here and nowhere else. Multiples of kSimdWidth.
constexpr size_t kPointBlock = 1024;
constexpr size_t kFaceBlock = 2048;

// Calls fn(begin, end) for the blocks [k*block, min((k+1)*block, count)).
template <class Fn>
void parallel_for_blocks(size_t count, size_t block, Fn&& fn) {
  if (count == 0) return;
  const size_t block_count = (count + block - 1) / block;
#ifdef POSELOD_SERIAL
  for (size_t b = 0; b < block_count; ++b) fn(b * block, b * block + block < count ? b * block + block : count);
#else
  if (block_count == 1) {
    fn(size_t(0), count);
    return;
  }
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, block_count, 1),
      [&](const tbb::blocked_range<size_t>& r) {
        for (size_t b = r.begin(); b != r.end(); ++b) {
          const size_t begin = b * block, end = begin + block < count ? begin + block : count;
          fn(begin, end);
        }
      },
      tbb::simple_partitioner());
#endif
}

}  // namespace internal
}  // namespace poselod
