// SPDX-License-Identifier: MIT
#include "procedural/figure_shape.h"


namespace poselod {
namespace procedural {

std::vector<Part> figure_parts() {
  std::vector<Part> parts;
  // Trunk.
  parts.push_back(make_part({-0.075, 0.97, 0}, {0.075, 0.97, 0}, 0.105, 0.105));  // pelvis
  parts.push_back(make_part({0, 1.0, 0}, {0, 1.32, 0}, 0.11, 0.13));               // abdomen
  parts.push_back(make_part({-0.06, 1.38, 0}, {0.06, 1.38, 0}, 0.135, 0.135));     // chest
  parts.push_back(make_part({0, 1.5, 0}, {0, 1.66, 0}, 0.05, 0.05));               // neck
  parts.push_back(make_part({0, kHeadCentreY, 0.015}, {0, kHeadCentreY, 0.015}, kHeadRadius, kHeadRadius));
  // Limbs, left side (+X) then mirrored.
  const Part left[] = {
      make_part({0.04, 1.46, 0}, {0.18, kArmY, 0}, 0.07, 0.06),          // shoulder (deltoid)
      make_part({0.18, kArmY, 0}, {0.45, kArmY, 0}, 0.055, 0.047),       // upper arm
      make_part({0.45, kArmY, 0}, {0.70, kArmY, 0}, 0.045, 0.036),       // forearm
      make_part({0.72, kArmY, 0}, {kHandTipX, kArmY, 0}, 0.035, 0.035),  // hand
      make_part({0.1, 0.95, 0}, {0.1, 0.52, 0}, 0.085, 0.06),            // thigh
      make_part({0.1, 0.52, 0}, {0.1, 0.1, 0}, 0.055, 0.04),             // shin
      make_part({0.1, 0.06, -0.02}, {0.1, 0.035, 0.17}, 0.055, 0.035),   // foot
  };
  for (const Part& p : left) parts.push_back(p);
  for (const Part& p : left) parts.push_back(make_part(mirror_x(p.a), mirror_x(p.b), p.ra, p.rb));
  return parts;
}

std::vector<JointSpec> figure_joints() {
  std::vector<JointSpec> j = {
      {"Hips", -1, {0, 1.0, 0}},
      {"Spine", kHips, {0, 1.1, 0}},
      {"Spine1", kSpine, {0, 1.25, 0}},
      {"Spine2", kSpine1, {0, 1.4, 0}},
      {"Neck", kSpine2, {0, 1.55, 0}},
      {"Head", kNeck, {0, 1.65, 0}},
      {"HeadTop_End", kHead, {0, kFigureHeight, 0}},
      {"LeftShoulder", kSpine2, {0.05, kArmY, 0}},
      {"LeftArm", kLeftShoulder, {0.18, kArmY, 0}},
      {"LeftForeArm", kLeftArm, {0.45, kArmY, 0}},
      {"LeftHand", kLeftForeArm, {0.70, kArmY, 0}},
      {"RightShoulder", kSpine2, {-0.05, kArmY, 0}},
      {"RightArm", kRightShoulder, {-0.18, kArmY, 0}},
      {"RightForeArm", kRightArm, {-0.45, kArmY, 0}},
      {"RightHand", kRightForeArm, {-0.70, kArmY, 0}},
      {"LeftUpLeg", kHips, {0.1, 0.95, 0}},
      {"LeftLeg", kLeftUpLeg, {0.1, 0.52, 0}},
      {"LeftFoot", kLeftLeg, {0.1, 0.1, 0}},
      {"LeftToeBase", kLeftFoot, {0.1, 0.03, 0.12}},
      {"LeftToe_End", kLeftToeBase, {0.1, 0.03, 0.2}},
      {"RightUpLeg", kHips, {-0.1, 0.95, 0}},
      {"RightLeg", kRightUpLeg, {-0.1, 0.52, 0}},
      {"RightFoot", kRightLeg, {-0.1, 0.1, 0}},
      {"RightToeBase", kRightFoot, {-0.1, 0.03, 0.12}},
      {"RightToe_End", kRightToeBase, {-0.1, 0.03, 0.2}},
  };
  return j;
}

}  // namespace procedural
}  // namespace poselod
