// SPDX-License-Identifier: MIT
#pragma once

// The collapse engine's priority queue: a 4-ary min-heap of 16-byte edge entries, ordered by
// (cost, a, b). The order is total over (cost, a, b), so the sequence of pops does not depend on
// the heap's layout (entries equal in all three differ only in `stamp`, and then at most one of
// them is current). A 4-ary heap is half as deep as a binary one and its four children share a
// cache line, which is what matters at a million entries.
//
// `stamp` is the sum of the two points' version counters when the entry was pushed; versions only
// grow, so the sum is unchanged exactly when neither point changed (lazy invalidation).
// Single-threaded; no allocation except growth of the backing vector.

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace poselod {
namespace internal {

struct EdgeEntry {
  float cost;
  uint32_t a, b;  // a < b
  uint32_t stamp;
};

class EdgeHeap {
 public:
  bool empty() const { return items_.empty(); }
  size_t size() const { return items_.size(); }
  void clear() { items_.clear(); }
  void reserve(size_t n) { items_.reserve(n); }

  void push(const EdgeEntry& e) {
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
  void append(const EdgeEntry& e) { items_.push_back(e); }
  void heapify() {
    const size_t n = items_.size();
    if (n < 2) return;
    for (size_t i = (n - 2) / 4 + 1; i-- > 0;) sift_down(i);
  }

  EdgeEntry pop() {
    const EdgeEntry top = items_[0];
    items_[0] = items_.back();
    items_.pop_back();
    if (!items_.empty()) sift_down(0);
    return top;
  }

 private:
  static bool less(const EdgeEntry& x, const EdgeEntry& y) {
    if (x.cost != y.cost) return x.cost < y.cost;
    if (x.a != y.a) return x.a < y.a;
    return x.b < y.b;
  }

  void sift_down(size_t i) {
    const size_t n = items_.size();
    const EdgeEntry e = items_[i];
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

  std::vector<EdgeEntry> items_;
};

}  // namespace internal
}  // namespace poselod
