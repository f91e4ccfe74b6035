// SPDX-License-Identifier: MIT
#pragma once

// The procedural figure's proportions: its round-cone parts and its joints (metres, y up, the
// soles at y = 0, facing +z, in a T-pose).

#include <cstdint>
#include <vector>

#include "procedural/implicit_surface.h"
#include "procedural/rig_building.h"

namespace poselod {
namespace procedural {

// Figure dimensions (metres).
constexpr double kHeadCentreY = 1.74;
constexpr double kHeadRadius = 0.11;
constexpr double kFigureHeight = kHeadCentreY + kHeadRadius;  // top of the head; the soles are at y = 0
constexpr double kArmY = 1.5;                                  // the arms' axis in the T-pose
constexpr double kHandTipX = 0.80;                             // end of the hand capsule's axis

// The round cones whose smooth union is the figure's surface.
std::vector<Part> figure_parts();

// Joint indices of the figure (node order).
enum FigureJoint : uint16_t {
  kHips, kSpine, kSpine1, kSpine2, kNeck, kHead, kHeadTopEnd,
  kLeftShoulder, kLeftArm, kLeftForeArm, kLeftHand,
  kRightShoulder, kRightArm, kRightForeArm, kRightHand,
  kLeftUpLeg, kLeftLeg, kLeftFoot, kLeftToeBase, kLeftToeEnd,
  kRightUpLeg, kRightLeg, kRightFoot, kRightToeBase, kRightToeEnd,
  kFigureJointCount
};

// The figure's joints in FigureJoint order, at their bind positions.
std::vector<JointSpec> figure_joints();

}  // namespace procedural
}  // namespace poselod
