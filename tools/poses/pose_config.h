// SPDX-License-Identifier: MIT
#pragma once

// Pose-config files (--pose-config FILE): JSON mapping joint-name glob patterns to per-joint
// distributions. The format is documented in the README ("Pose configuration"):
//
//   {
//     "source": "auto",              optional: auto | clips | fitted | table | mixed
//     "clip_fraction": 0.5,          optional: share of clip frames in a mixed set
//     "default": { ... },            optional: replaces the built-in range for unmatched joints
//     "joints": [ { "match": "*LeftLeg", "flex": [0, 140], "toward": "back" }, ... ]
//   }
//
// A joint entry may give: "flex", "side", "twist" (degrees: [lo, hi] for a box, a number for a
// fixed angle, or {"mean": m, "sigma": s, "limits": [lo, hi]} for a clipped Gaussian), "toward"
// and "side_toward" (forward, back, up, down, out, in), "cone" (degrees), "fixed": true,
// "bone_axis" and "flex_axis" (explicit vectors in the parent's frame), "translate" and
// "scale" ({"x": range, "y": range, "z": range}, model units and factors). Patterns use '*' and
// '?', are case-sensitive, and a pattern without ':' is also tried on the name after the last ':'
// (so "LeftLeg" matches "mixamorig:LeftLeg"). The last entry that matches a joint wins.

#include <string>

#include "poselod/offline/pose_model.h"
#include "poselod/offline/skeleton.h"

namespace poselod {

struct PoseConfig {
  std::string source;         // empty: not given
  double clip_fraction = -1;  // < 0: not given
  bool has_default = false;
  JointPoseSpec default_spec;
  struct Entry {
    std::string pattern;
    JointPoseSpec spec;
  };
  std::vector<Entry> entries;
};

// Parses a config file; errors name the file and the offending field.
bool load_pose_config(const std::string& path, PoseConfig* out, std::string* error);

// Applies the config to `model` (one spec per skeleton node): every joint node takes the
// default (when given) and then the last matching entry. Returns the number of joints matched.
size_t apply_pose_config(const PoseConfig& config, const Skeleton& skeleton, PoseModel* model);

bool glob_match(const std::string& pattern, const std::string& text);

}  // namespace poselod
