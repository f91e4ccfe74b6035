// SPDX-License-Identifier: MIT
#pragma once

// AnimationClip: keyframed node transforms (glTF animation channels on translation, rotation and
// scale; morph weights are ignored). Sampling evaluates every channel at a time in seconds with
// its interpolation (LINEAR with quaternion slerp for rotations, STEP, CUBICSPLINE Hermite),
// clamping outside the key range, and leaves unanimated nodes at their rest transform.

#include <cstdint>
#include <string>
#include <vector>

#include "poselod/base/status.h"
#include "poselod/offline/skeleton.h"

namespace poselod {

enum class Interpolation : uint8_t { kLinear = 0, kStep = 1, kCubicSpline = 2 };
enum class ChannelPath : uint8_t { kTranslation = 0, kRotation = 1, kScale = 2 };

struct AnimationChannel {
  uint32_t node = 0;
  ChannelPath path = ChannelPath::kTranslation;
  Interpolation interpolation = Interpolation::kLinear;
  std::vector<float> times;   // ascending, seconds
  std::vector<float> values;  // per key: 3 (t, s) or 4 (r) floats; CUBICSPLINE: in-tangent, value, out-tangent
};

struct AnimationClip {
  std::string name;
  std::vector<AnimationChannel> channels;

  double start_time() const;
  double end_time() const;
  double duration() const { return end_time() - start_time(); }

  // Fails with kInvalidArgument if a channel's node is out of range, times are empty, not
  // finite or decreasing, or the value count does not match the key count.
  Status validate(const Skeleton& skeleton, std::string* out_message = nullptr) const;

  // Local transforms of every node at `time` (rest TRS where no channel animates).
  void sample(const Skeleton& skeleton, double time, std::vector<NodeTrs>* out) const;
};

}  // namespace poselod
