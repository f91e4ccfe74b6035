// SPDX-License-Identifier: MIT
#pragma once

// Building blocks shared by the procedural rigs: a skeleton from joint specs, capped and
// normalized influences, animation channels from keys, vertex attributes.

#include <cstdint>
#include <string>
#include <vector>

#include "poselod/offline/animation_clip.h"
#include "poselod/offline/skeleton.h"
#include "poselod/offline/skinned_mesh.h"
#include "procedural/rig_math.h"

namespace poselod {
namespace procedural {

struct JointSpec {
  const char* name;
  int32_t parent;  // index into the spec list (parents come first), -1 for the root
  V3 position;     // bind / rest global position; rest rotations are the identity
};

Skeleton build_skeleton(const std::vector<JointSpec>& specs, const std::string& skin_name);

struct Influence {
  uint16_t joint = 0;
  double weight = 0;
};

// Heavier first; equal weights by ascending joint so the order never depends on the input order.
bool heavier(const Influence& a, const Influence& b);

void prepare_influences(SkinnedMesh* mesh, uint16_t joint_count, size_t vertex_count);

// Keeps the 4 heaviest influences, drops those below `drop_below` of their sum, renormalizes and
// stores them sorted by weight (unused slots: joint 0, weight 0). So that the weights stay
// continuous over the surface, the cut is soft: the kept weights are lowered by the larger of the
// fifth-heaviest weight and the threshold (an influence fades to 0 as it reaches either, instead
// of jumping). The heaviest float weight absorbs the rounding so that the float weights sum to 1.
void store_influences(std::vector<Influence> list, double drop_below, size_t v, SkinnedMesh* mesh);

AnimationChannel rotation_channel(uint32_t node, const std::vector<float>& times, const std::vector<Quat>& keys);

AnimationChannel translation_channel(uint32_t node, const std::vector<float>& times, const std::vector<V3>& keys);

void add_attributes(SkinnedMesh* mesh, std::vector<float> normals, std::vector<float> uvs);

}  // namespace procedural
}  // namespace poselod
