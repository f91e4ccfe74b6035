// SPDX-License-Identifier: MIT
#pragma once

// Built-in pose models for files without a usable pose distribution.
//
// humanoid_pose_model: joint ranges of a human body, keyed on common rig naming: Mixamo
// ("mixamorig:LeftUpLeg"; any prefix up to the last ':' is ignored), Blender Rigify
// ("DEF-thigh.L", "DEF-spine.003"), the Unreal mannequin ("thigh_l", "calf_l", "spine_02") and
// plain names ("LeftLeg", "upperarm.R"). Ranges are anatomically plausible active ranges of motion,
// measured from a T-pose bind: knees and elbows bend one way (0..140 degrees), hips flex -20..120,
// shoulders swing forward -40..110 and down to the side 85, spine segments and neck modestly
// (-15..30 each), wrists -70..80, fingers curl 0..90, twist where the anatomy has it. The root
// (hips/pelvis) stays fixed: moving it moves the whole body rigidly, which the metric ignores.
// `out_recognized` is true when the core limbs (both thighs, shins, upper arms and forearms) and
// a spine joint were found; unmatched joints then get the generic range.
//
// generic_pose_model: for rigs the table does not know: every non-root joint swings uniformly
// (by solid angle) within a 30 degree cone and twists by up to 15 degrees either way. Modest on
// purpose: it tells the simplifier that every joint bends a little, so bending regions keep
// detail, without pretending to know which way a joint bends.

#include <string>

#include "poselod/offline/pose_model.h"
#include "poselod/offline/skeleton.h"

namespace poselod {

PoseModel humanoid_pose_model(const Skeleton& skeleton, bool* out_recognized = nullptr);
PoseModel generic_pose_model(const Skeleton& skeleton);

// The name with any "prefix:" removed, lowercased, and Rigify's DEF-/ORG-/MCH- prefixes dropped.
std::string canonical_joint_name(const std::string& name);

}  // namespace poselod
