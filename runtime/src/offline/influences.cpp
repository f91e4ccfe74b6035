// SPDX-License-Identifier: MIT
#include "poselod/offline/influences.h"

#include <algorithm>
#include <cmath>

namespace poselod {
namespace {

struct Pair {
  uint16_t joint;
  double weight;
};

InfluenceSet finish(Pair* pairs, uint32_t n, uint32_t cap) {
  // Insertion sort: n <= 16, and std::sort trips -Warray-bounds on small fixed arrays.
  for (uint32_t i = 1; i < n; ++i) {
    const Pair p = pairs[i];
    uint32_t k = i;
    while (k > 0 && (pairs[k - 1].weight < p.weight || (pairs[k - 1].weight == p.weight && pairs[k - 1].joint > p.joint))) {
      pairs[k] = pairs[k - 1];
      --k;
    }
    pairs[k] = p;
  }
  while (n > 0 && !(pairs[n - 1].weight > 0)) --n;
  if (cap > kMaxInfluences) cap = kMaxInfluences;
  if (n > cap) n = cap;
  double sum = 0;
  for (uint32_t i = 0; i < n; ++i) sum += pairs[i].weight;
  InfluenceSet out;
  out.count = n;
  for (uint32_t i = 0; i < n; ++i) {
    out.joint[i] = pairs[i].joint;
    out.weight[i] = float(pairs[i].weight / sum);
  }
  return out;
}

}  // namespace

InfluenceSet blend_influences(const InfluenceSet& a, const InfluenceSet& b, double t, uint32_t cap) {
  Pair pairs[2 * kMaxInfluences];
  uint32_t n = 0;
  auto add = [&](uint16_t joint, double w) {
    for (uint32_t i = 0; i < n; ++i) {
      if (pairs[i].joint == joint) {
        pairs[i].weight += w;
        return;
      }
    }
    pairs[n++] = {joint, w};
  };
  for (uint32_t i = 0; i < a.count; ++i) add(a.joint[i], (1.0 - t) * double(a.weight[i]));
  for (uint32_t i = 0; i < b.count; ++i) add(b.joint[i], t * double(b.weight[i]));
  return finish(pairs, n, cap);
}

InfluenceSet normalize_influences(const InfluenceSet& in, uint32_t cap) {
  Pair pairs[kMaxInfluences];
  uint32_t n = 0;
  for (uint32_t i = 0; i < in.count && i < kMaxInfluences; ++i) {
    bool merged = false;
    for (uint32_t k = 0; k < n; ++k) {
      if (pairs[k].joint == in.joint[i]) {
        pairs[k].weight += in.weight[i];
        merged = true;
        break;
      }
    }
    if (!merged) pairs[n++] = {in.joint[i], double(in.weight[i])};
  }
  return finish(pairs, n, cap);
}

void quantize_weights(const float* weights, uint32_t count, uint32_t max_value, uint32_t* out) {
  double sum = 0;
  for (uint32_t i = 0; i < count; ++i) sum += weights[i] > 0 ? weights[i] : 0.0f;
  if (!(sum > 0)) {
    for (uint32_t i = 0; i < count; ++i) out[i] = i == 0 ? max_value : 0;
    return;
  }
  double rem[kMaxInfluences];
  uint32_t total = 0;
  for (uint32_t i = 0; i < count; ++i) {
    const double exact = (weights[i] > 0 ? weights[i] : 0.0f) / sum * max_value;
    out[i] = uint32_t(std::floor(exact));
    rem[i] = exact - out[i];
    total += out[i];
  }
  while (total < max_value) {
    uint32_t best = 0;
    for (uint32_t i = 1; i < count; ++i)
      if (rem[i] > rem[best]) best = i;
    ++out[best];
    rem[best] = -1.0;
    ++total;
  }
}

}  // namespace poselod
