// SPDX-License-Identifier: MIT
#pragma once

// The poses a measurement runs over:
//  - the bind pose;
//  - frames of the reference's own clips (`clips`: all | none | NAME,NAME), `frames_per_clip`
//    per clip at the centres of equal time slices;
//  - frames of clips from other files (`anim_from`), retargeted by joint name (retarget.h);
//  - `sampled` poses from the pose model (the built-in table or generic default, refined by a
//    pose config), with their own seed so they differ from a bake's.

#include <cstdint>
#include <string>
#include <vector>

#include "poses/pose_config.h"
#include "poses/pose_setup.h"
#include "gltf/gltf_import.h"
#include "posed_scene.h"
#include "poselod/offline/pose_sampler.h"

namespace poselod {

struct TestPoseOptions {
  bool bind = true;
  std::string clips = "all";
  size_t frames_per_clip = 8;
  std::vector<std::string> anim_from;  // files whose clips are retargeted
  std::string anim_clips = "all";       // which of their clips
  size_t sampled = 0;
  uint64_t seed = 7;
  SamplerKind sampler = SamplerKind::kLatinHypercube;
  const PoseConfig* config = nullptr;
};

bool make_test_poses(const ImportedScene& ref, const TestPoseOptions& options, std::vector<TestPose>* out,
                     std::string* error);

// One frame of one of the reference's clips.
TestPose clip_pose(const ImportedScene& ref, const AnimationClip& clip, double time);


}  // namespace poselod
