// SPDX-License-Identifier: MIT
#pragma once

// Skin influence sets: up to kMaxInfluences (joint, weight) pairs, kept sorted by weight
// (descending, ties by joint index) with weights summing to 1.

#include <cstdint>

#include "poselod/offline/skinned_mesh.h"

namespace poselod {

struct InfluenceSet {
  uint32_t count = 0;
  uint16_t joint[kMaxInfluences] = {};
  float weight[kMaxInfluences] = {};
};

// (1 - t) * a + t * b, merged by joint, the `cap` largest kept, renormalized to sum 1.
InfluenceSet blend_influences(const InfluenceSet& a, const InfluenceSet& b, double t, uint32_t cap);

// Sorts, drops zero weights, keeps the `cap` largest and renormalizes.
InfluenceSet normalize_influences(const InfluenceSet& in, uint32_t cap);

// Quantizes normalized weights to integers summing exactly to `max_value` (255 or 65535) by
// largest remainder; ties go to the earlier slot. `out` receives `count` values.
void quantize_weights(const float* weights, uint32_t count, uint32_t max_value, uint32_t* out);

}  // namespace poselod
