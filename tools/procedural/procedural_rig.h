// SPDX-License-Identifier: MIT
#pragma once

// Procedural skinned test characters, used by the tests, the demo bake and the benchmarks.
//
// make_leg: the paper's leg (DeCoro & Rusinkiewicz 2005, figure 3): a tapered open tube standing
// on +Y with two bones, "Thigh" (root, at the top) and "Shin" (at the knee, half way down), with
// weights blended smoothly across a band around the knee. The knee bends one way: positive
// flexion swings the shin backwards (towards -Z). The tube has a UV seam (a duplicated column
// of vertices at u = 0 / 1) and open borders at both ends. One clip, "Bend", flexes the knee
// 0 -> 90 -> 0 degrees over 2 s.
//
// make_figure: a humanoid of about 1.8 m in a T-pose (Y up, facing +Z, its left at +X) with 25
// joints named like a Mixamo rig without prefix (Hips, Spine, Spine1, Spine2, Neck, Head,
// HeadTop_End, Left/RightShoulder, Arm, ForeArm, Hand, UpLeg, Leg, Foot, ToeBase, Toe_End). The
// surface is the zero set of a smooth union of capsules, extracted by marching tetrahedra
// (watertight, manifold), with smooth distance-based weights (at most 4 influences per vertex),
// normals from the field gradient and cylindrical UVs with a seam at the back. Clips: "Walk" (1 s
// loop) and "Crouch" (2 s). `resolution` is the number of grid cells across the figure's height;
// the triangle count grows with its square (about 5 * resolution^2: 20k triangles at 64).
//
// Both are deterministic: the same options give the same mesh bit for bit.

#include <cstddef>
#include <string>
#include <vector>

#include "poselod/offline/animation_clip.h"
#include "poselod/offline/skeleton.h"
#include "poselod/offline/pose_model.h"
#include "poselod/offline/skinned_mesh.h"
#include "poselod/offline/skinning_poses.h"

namespace poselod {

struct ProceduralRig {
  std::string name;
  Skeleton skeleton;  // finalized; nodes are the joints, skin 0 lists every node
  SkinnedMesh mesh;   // one material (0), attributes NORMAL and TEXCOORD_0, 4 influence slots
  std::vector<AnimationClip> clips;
};

struct LegOptions {
  size_t rings = 40;         // vertex rings along the tube (>= 4)
  size_t segments = 24;      // vertices around the tube (>= 3), plus one seam column
  double length = 1.0;       // metres, hip to ankle
  double top_radius = 0.12;
  double bottom_radius = 0.08;
  double blend_width = 0.2;  // fraction of the length over which the weights blend at the knee
};

struct FigureOptions {
  size_t resolution = 64;    // grid cells across the figure's height (>= 16)
  size_t smoothing_iterations = 3;
};

ProceduralRig make_leg(const LegOptions& options = LegOptions());
ProceduralRig make_figure(const FigureOptions& options = FigureOptions());

// Skinning matrices of skin 0 for `count` poses sampled from `model` (default sampler and seed).
// False with a message if sampling fails.
bool sample_poses(const ProceduralRig& rig, const PoseModel& model, size_t count, SkinningPoses* out,
                  std::string* error);
// The same from the built-in humanoid table for the rig's skeleton (the generic default when it is
// not recognized; `humanoid` tells which).
bool sample_table_poses(const ProceduralRig& rig, size_t count, SkinningPoses* out, std::string* error,
                        bool* humanoid = nullptr);

}  // namespace poselod
