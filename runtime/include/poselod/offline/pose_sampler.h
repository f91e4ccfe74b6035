// SPDX-License-Identifier: MIT
#pragma once

// PoseSamplerJob: draws the poses a bake integrates over. A pose set mixes
//  - `model_pose_count` poses from a PoseModel, with one of three samplers over the joint
//    parameters (3 rotation parameters per moving joint, plus translation and scale where they
//    vary), each mapped through the parameter's inverse CDF:
//      kLatinHypercube: every parameter's range cut into N strata, one sample per stratum,
//                       strata paired by seeded random permutations (default; covers every joint's
//                       range evenly for any N);
//      kStratified:     the paper's recursive stratified sampling (Press et al.): bisect the
//                       region along its longest side, half the samples to each half, uniform
//                       sampling below 2 samples;
//      kRandom:         independent uniform samples (for comparisons);
//  - `clip_pose_count` frames of animation clips as the empirical distribution, at times
//    stratified (one per stratum, jittered) over the clips' concatenated durations;
//  - optionally the bind pose with weight `bind_weight`.
// The other poses share the remaining weight equally. Deterministic: a fixed seed gives the same
// poses on any machine and thread count (single-threaded; the work is tiny).

#include <cstdint>
#include <string>
#include <vector>

#include "poselod/base/status.h"
#include "poselod/offline/animation_clip.h"
#include "poselod/offline/pose_model.h"
#include "poselod/offline/pose_set.h"
#include "poselod/offline/skeleton.h"

namespace poselod {

enum class SamplerKind : uint8_t { kLatinHypercube = 0, kStratified = 1, kRandom = 2 };

const char* to_string(SamplerKind kind);

struct PoseSamplerJob {
  // Fails with kInvalidArgument (message in `out_message`) if the skeleton is null, the model is
  // null while model_pose_count > 0 or fails validate(), clip poses are asked for without clips,
  // a clip fails validate(), the total pose count is 0, or bind_weight is outside [0, 1).
  Status validate(std::string* out_message = nullptr) const;
  Status run(std::string* out_message = nullptr) const;

  const Skeleton* skeleton = nullptr;  // finalized
  const PoseModel* model = nullptr;
  std::vector<const AnimationClip*> clips;
  size_t model_pose_count = 0;
  size_t clip_pose_count = 0;
  SamplerKind sampler = SamplerKind::kLatinHypercube;
  uint64_t seed = 1;
  double bind_weight = 0;
  PoseSet* out = nullptr;
};

// Fits a PoseModel to clips: for every node that the clips rotate, a box over the observed
// (flex, side, twist) relative to the bind pose with a 10% margin; untouched nodes stay fixed.
PoseModel fit_pose_model(const Skeleton& skeleton, const std::vector<const AnimationClip*>& clips,
                         const BodyFrame& body, size_t frames_per_clip = 60);

// Largest rotation, in radians, of any joint across the frames of the clips relative to each
// clip's first frame: a measure of whether the clips move at all.
double clip_motion_range(const Skeleton& skeleton, const std::vector<const AnimationClip*>& clips,
                         size_t frames_per_clip = 30);

}  // namespace poselod
