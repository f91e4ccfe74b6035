// SPDX-License-Identifier: MIT
// The collapse queue: every edge at the cost of its cheapest option. The heap uses lazy
// invalidation: an entry carries the version stamps of its two points and is dropped when either
// point has changed since it was pushed.
#include "internal/collapse_engine.h"

#include <algorithm>

#include "internal/parallel.h"

namespace poselod {
namespace internal {

bool CollapseEngine::edge_entry(uint32_t a, uint32_t b, EdgeEntry* out) const {
  Candidate opts[3];
  const int n = options_for_edge(a, b, opts);
  if (n == 0) return false;
  double best = opts[0].cost;
  for (int i = 1; i < n; ++i) best = std::min(best, opts[i].cost);
  const uint32_t lo = std::min(a, b), hi = std::max(a, b);
  *out = {float(best), lo, hi, version_[lo] + version_[hi]};
  return true;
}

void CollapseEngine::push_edge(uint32_t a, uint32_t b) {
  EdgeEntry e;
  if (edge_entry(a, b, &e)) heap_.push(e);
}

void CollapseEngine::build_heap() {
  heap_.clear();
  std::vector<uint64_t> edges;
  edges.reserve(alive_triangle_count_ * 3);
  for (size_t t = 0; t < tri_alive_.size(); ++t) {
    if (!tri_alive_[t]) continue;
    for (int c = 0; c < 3; ++c) {
      const uint32_t a = tri_points_[t * 3 + c], b = tri_points_[t * 3 + (c + 1) % 3];
      edges.push_back((uint64_t(std::min(a, b)) << 32) | std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  // Every edge evaluated in parallel (the evaluation only reads), then queued in edge order.
  std::vector<EdgeEntry> entries(edges.size());
  std::vector<uint8_t> has(edges.size(), 0);
  parallel_for_blocks(edges.size(), kFaceBlock, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i)
      has[i] = edge_entry(uint32_t(edges[i] >> 32), uint32_t(edges[i] & 0xffffffffu), &entries[i]);
  });
  heap_.reserve(edges.size() * 2);
  for (size_t i = 0; i < edges.size(); ++i)
    if (has[i]) heap_.append(entries[i]);
  heap_.heapify();
}

}  // namespace internal
}  // namespace poselod
