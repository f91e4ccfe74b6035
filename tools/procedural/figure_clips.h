// SPDX-License-Identifier: MIT
#pragma once

// The procedural figure's animation clips: a walk and a crouch.

#include <vector>

#include "poselod/offline/animation_clip.h"
#include "poselod/offline/skeleton.h"

namespace poselod {
namespace procedural {

std::vector<float> key_times(int count, double step);

AnimationClip figure_walk();

AnimationClip figure_crouch(const Skeleton& skeleton);

}  // namespace procedural
}  // namespace poselod
