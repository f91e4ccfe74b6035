// SPDX-License-Identifier: MIT
#pragma once

// PoseModel: a probability distribution over skeleton poses, one independent distribution per
// node (DeCoro & Rusinkiewicz 2005, section 3.3: rho(P) = prod_b rho_b).
//
// A joint's rotation is sampled relative to its bind local transform and applied in its parent's
// frame, in swing-twist form about three anatomical axes taken at the bind pose:
//  - `bone`: the joint's bone direction (towards its children; for a leaf, away from its parent);
//  - `flex`: the direction the bone tip swings to for positive flex angles;
//  - `side`: the direction it swings to for positive side angles (perpendicular to both).
// The bone is swung to  s = cos(side) * (cos(flex) * bone + sin(flex) * flexdir) + sin(side) * sidedir
// by the shortest rotation, after a twist about the bone. A box over (flex, side) is sampled
// uniformly by solid angle (sin(side) uniform: an equal-area latitude-longitude patch, as in
// Arvo 1995), not as a cube of Euler angles; a cone samples the swing uniformly by solid angle
// within a half-angle. Gaussians (preferred angle, stiffness) are clipped at their limits.
// Optional translation offsets (parent frame, model units) and scale factors per axis.
//
// Axis directions are named in body terms (forward, back, up, down, out = away from the body's
// midline, in) and resolved from the bind skeleton and a body frame (up and forward vectors), so
// one table works for any rig whose joints point the usual way. Explicit parent-frame vectors
// can be given instead.

#include <cstdint>
#include <string>
#include <vector>

#include "poselod/base/status.h"
#include "poselod/offline/skeleton.h"

namespace poselod {

enum class DistributionKind : uint8_t { kFixed = 0, kBox = 1, kGaussian = 2 };

struct ParamDistribution {
  DistributionKind kind = DistributionKind::kFixed;
  double lo = 0, hi = 0;        // limits (box range; a Gaussian is clipped to them)
  double mean = 0, sigma = 0;   // Gaussian preferred value and stiffness; kFixed uses `mean`

  static ParamDistribution fixed(double value) { return {DistributionKind::kFixed, value, value, value, 0}; }
  static ParamDistribution box(double lo, double hi) { return {DistributionKind::kBox, lo, hi, 0.5 * (lo + hi), 0}; }
  static ParamDistribution gaussian(double mean, double sigma, double lo, double hi) {
    return {DistributionKind::kGaussian, lo, hi, mean, sigma};
  }
  bool varies() const { return kind != DistributionKind::kFixed && (hi > lo); }
};

enum class BodyDirection : uint8_t { kForward = 0, kBack, kUp, kDown, kOut, kIn };

struct JointPoseSpec {
  // Rotation, radians. With `cone_angle` > 0 the swing is uniform by solid angle within the cone
  // and `flex` / `side` are ignored.
  ParamDistribution flex, side, twist;
  double cone_angle = 0;
  BodyDirection flex_toward = BodyDirection::kForward;
  BodyDirection side_toward = BodyDirection::kOut;
  bool explicit_axes = false;         // use bone_axis / flex_axis below (parent frame)
  double bone_axis[3] = {0, 1, 0};
  double flex_axis[3] = {0, 0, 1};
  ParamDistribution translate[3] = {ParamDistribution::fixed(0), ParamDistribution::fixed(0), ParamDistribution::fixed(0)};
  ParamDistribution scale[3] = {ParamDistribution::fixed(1), ParamDistribution::fixed(1), ParamDistribution::fixed(1)};

  // A parameter moves the joint when it varies or is fixed away from the bind value.
  static bool moves(const ParamDistribution& p, double rest) { return p.varies() || p.mean != rest; }
  bool rotates() const { return cone_angle > 0 || moves(flex, 0) || moves(side, 0) || moves(twist, 0); }
  bool translates() const { return moves(translate[0], 0) || moves(translate[1], 0) || moves(translate[2], 0); }
  bool scales() const { return moves(scale[0], 1) || moves(scale[1], 1) || moves(scale[2], 1); }
  bool fixed() const { return !rotates() && !translates() && !scales(); }
};

// Orthonormal anatomical axes of one joint in its parent's frame.
struct JointAxes {
  double bone[3] = {0, 1, 0};
  double flex[3] = {0, 0, 1};
  double side[3] = {1, 0, 0};
};

struct BodyFrame {
  double up[3] = {0, 1, 0};
  double forward[3] = {0, 0, 1};
  int32_t root = -1;  // node whose bind position defines the midline (-1: the origin)
};

struct PoseModel {
  std::vector<JointPoseSpec> joints;  // one per skeleton node
  BodyFrame body;
  std::string description;           // what the model is, for reports ("humanoid table (mixamo)")

  // Fails with kInvalidArgument if `joints` does not have one entry per node, a limit is
  // reversed or not finite, a sigma is negative, a side range leaves [-90, 90] degrees, a cone
  // angle leaves [0, 180] degrees, a scale limit is not positive, or explicit axes are zero or
  // parallel.
  Status validate(const Skeleton& skeleton, std::string* out_message = nullptr) const;

  // Anatomical axes of every node in its parent's frame (requires a finalized skeleton).
  std::vector<JointAxes> axes(const Skeleton& skeleton) const;

  size_t varying_joint_count() const;
};

// A model in which every node stays at its bind pose.
PoseModel fixed_pose_model(const Skeleton& skeleton);

}  // namespace poselod
