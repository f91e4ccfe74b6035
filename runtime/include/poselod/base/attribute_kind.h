// SPDX-License-Identifier: MIT
#pragma once

// How a vertex attribute is carried onto a vertex that a collapse creates or moves; the
// simplifier's meshes and the stream's attribute table (PlodAttribute::kind) both use it.

#include <cstdint>

namespace poselod {

enum class AttributeKind : uint8_t {
  kGeneric = 0,  // interpolated linearly (UVs, colours, custom data, morph deltas)
  kNormal = 1,   // interpolated, then renormalized (3 components)
  kTangent = 2,  // xyz interpolated and renormalized; w (handedness) taken from the nearer vertex
  kDiscrete = 3, // not interpolated: the nearer vertex's value (integer ids, flags)
};

}  // namespace poselod
