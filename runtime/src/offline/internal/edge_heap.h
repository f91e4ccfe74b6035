// SPDX-License-Identifier: MIT
#pragma once

// The collapse engine's priority queue: a 4-ary min-heap of 16-byte edge entries, ordered by
// (cost, a, b). Costs must be >= 0 or +inf (not NaN). The order is total over (cost, a, b), so the sequence of pops does not depend on
// the heap's layout (entries equal in all three differ only in `stamp`, and then at most one of
// them is current). A 4-ary heap is half as deep as a binary one and its four children share a
// cache line, which is what matters at a million entries.
//
// `stamp` is the sum of the two points' version counters when the entry was pushed; versions only
// grow, so the sum is unchanged exactly when neither point changed (lazy invalidation).
// Single-threaded; no allocation except growth of the backing vector.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "poselod/base/assert.h"

namespace poselod {
namespace internal {

struct EdgeEntry {
  float cost;
  uint32_t a, b;  // a < b
  uint32_t stamp;
};

// An entry as stored: (cost, a) packed into one 64-bit key. Costs are >= 0 (or +inf), whose bit
// patterns order like their values, so one integer compare orders by cost, then a.
struct PackedEdge {
  uint64_t key;
  uint32_t b, stamp;
};

class EdgeHeap {
 public:
  bool empty() const { return items_.empty(); }
  size_t size() const { return items_.size(); }
  void clear() { items_.clear(); }
  void reserve(size_t n) { items_.reserve(n); }

  void push(const EdgeEntry& entry) {
    const PackedEdge e = pack(entry);
    size_t i = items_.size();
    items_.push_back(e);
    while (i > 0) {
      const size_t parent = (i - 1) / 4;
      if (!less(e, items_[parent])) break;
      items_[i] = items_[parent];
      i = parent;
    }
    items_[i] = e;
  }

  // Appends without ordering; call heapify() before the next pop.
  void append(const EdgeEntry& e) { items_.push_back(pack(e)); }
  void heapify() {
    const size_t n = items_.size();
    if (n < 2) return;
    for (size_t i = (n - 2) / 4 + 1; i-- > 0;) sift_down(i);
  }

  // Drops every entry for which keep(entry) is false, then restores the heap order. The pop order
  // of the entries kept is unchanged (it depends only on the set of entries, see above).
  template <class Keep>
  void filter(Keep keep) {
    size_t n = 0;
    for (const PackedEdge& e : items_)
      if (keep(unpack(e))) items_[n++] = e;
    items_.resize(n);
    heapify();
  }

  EdgeEntry pop() {
    const PackedEdge top = items_[0];
    items_[0] = items_.back();
    items_.pop_back();
    if (!items_.empty()) sift_down(0);
    return unpack(top);
  }

 private:
  static PackedEdge pack(const EdgeEntry& e) {
    POSELOD_ASSERT(e.cost >= 0.0f, "edge costs are non-negative");
    uint32_t bits;
    const float cost = e.cost == 0.0f ? 0.0f : e.cost;  // -0 sorts as +0, as a float compare would
    std::memcpy(&bits, &cost, sizeof(bits));
    return {(uint64_t(bits) << 32) | e.a, e.b, e.stamp};
  }
  static EdgeEntry unpack(const PackedEdge& e) {
    const uint32_t bits = uint32_t(e.key >> 32);
    float cost;
    std::memcpy(&cost, &bits, sizeof(cost));
    return {cost, uint32_t(e.key), e.b, e.stamp};
  }
  static bool less(const PackedEdge& x, const PackedEdge& y) {
    return x.key < y.key || (x.key == y.key && x.b < y.b);
  }

  void sift_down(size_t i) {
    const size_t n = items_.size();
    const PackedEdge e = items_[i];
    for (;;) {
      const size_t first = 4 * i + 1;
      if (first >= n) break;
      size_t best = first;
      const size_t last = first + 4 < n ? first + 4 : n;
      for (size_t c = first + 1; c < last; ++c)
        if (less(items_[c], items_[best])) best = c;
      if (!less(items_[best], e)) break;
      items_[i] = items_[best];
      i = best;
    }
    items_[i] = e;
  }

  std::vector<PackedEdge> items_;
};

}  // namespace internal
}  // namespace poselod
