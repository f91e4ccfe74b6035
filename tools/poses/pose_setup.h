// SPDX-License-Identifier: MIT
#pragma once

// Chooses the pose distribution of a bake and samples it.
//
// Sources: "clips" (the selected clips' frames as the empirical distribution), "fitted" (per-joint
// ranges fitted to those frames), "table" (the built-in humanoid table for recognized rigs, the
// generic default otherwise; a pose config refines it), "mixed" (clip frames and table poses,
// `clip_fraction` of the poses from clips), and "auto":
//   - the selected clips move (some joint turns by more than 10 degrees within a clip):
//       mixed for a recognized humanoid or when a pose config is given, clips otherwise;
//   - they do not (no clips, or only a still pose such as a T-pose clip): table.
// Clip frames show how the character really moves; the table adds the range of motion that the
// file's few clips do not show but the game's other animations will.

#include <cstdint>
#include <string>
#include <vector>

#include "pose_config.h"
#include "poselod/offline/animation_clip.h"
#include "poselod/offline/pose_sampler.h"
#include "poselod/offline/pose_set.h"
#include "poselod/offline/skeleton.h"

namespace poselod {

struct PoseSetupOptions {
  size_t pose_count = 32;
  uint64_t seed = 1;
  SamplerKind sampler = SamplerKind::kLatinHypercube;
  std::string source = "auto";       // auto | clips | fitted | table | mixed
  std::string clips = "all";         // all | none | NAME,NAME
  double clip_fraction = 0.5;
  double bind_weight = 0;
  const PoseConfig* config = nullptr;
};

struct PoseSetup {
  PoseSet poses;
  std::string source;       // the source used (auto resolved)
  std::string description;  // human-readable summary for logs and reports
  std::vector<std::string> clip_names;
  double clip_motion_degrees = 0;
  bool humanoid = false;
};

// Clip selection shared by the commands: "all", "none" or a comma-separated list of names; an
// unknown name is an error that lists the clips there are.
bool select_clips(const std::vector<AnimationClip>& clips, const std::string& selection,
                  std::vector<const AnimationClip*>* out, std::string* error);

bool setup_poses(const Skeleton& skeleton, const std::vector<AnimationClip>& clips, const PoseSetupOptions& options,
                 PoseSetup* out, std::string* error);

}  // namespace poselod
