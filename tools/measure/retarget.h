// SPDX-License-Identifier: MIT
#pragma once

// Retargets poses of another file's clips onto a target skeleton with the same joint names
// (matching the part after the last ':' when prefixes differ, e.g. two Mixamo exports).
//
// Joint axes differ between exports of the same rig, so local rotations cannot be copied (the
// naive local delta bends knees backwards). Instead each matched joint takes the source joint's
// world-space rotation change from its bind pose (each file's bind pose, posed_scene.h),
// carried through the best-fit rotation between the two bind skeletons (Horn's quaternion fit
// of the matched joints' bind positions, after centring and scaling each to unit size). Bone
// lengths stay the target's; the topmost matched joint (the hips) moves by the source's
// displacement from bind, rotated the same way and scaled by the ratio of hip heights.
// Unmatched target joints follow their parents rigidly.

#include <string>
#include <vector>

#include "gltf/gltf_import.h"
#include "posed_scene.h"

namespace poselod {

class Retargeter {
 public:
  // Fails when fewer than three joints match by name.
  bool init(const ImportedScene& source, const ImportedScene& target, std::string* error);

  // The target pose for the source clip at `time`.
  TestPose pose(const AnimationClip& clip, double time) const;

  size_t matched_count() const { return matched_; }

 private:
  const ImportedScene* source_ = nullptr;
  const ImportedScene* target_ = nullptr;
  std::vector<Affine3> source_bind_, target_bind_;  // bind globals (posed_scene.h bind_globals)
  std::vector<Affine3> target_bind_local_;          // the target's bind locals
  std::vector<int32_t> source_of_;  // per target node: matched source node or -1
  int32_t root_ = -1;               // topmost matched target joint
  double rotation_[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // source world -> target world
  double height_ratio_ = 1;
  size_t matched_ = 0;
};

}  // namespace poselod
