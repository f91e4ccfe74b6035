// SPDX-License-Identifier: MIT
#include "procedural/figure_clips.h"

#include <cmath>

#include "procedural/figure_shape.h"
#include "procedural/rig_building.h"
#include "procedural/rig_math.h"

namespace poselod {
namespace procedural {

std::vector<float> key_times(int count, double step) {
  std::vector<float> t;
  for (int k = 0; k < count; ++k) t.push_back(float(k * step));
  return t;
}

AnimationClip figure_walk() {
  constexpr int kKeys = 9;  // every 1/8 s over the 1 s loop; the last key repeats the first
  const std::vector<float> times = key_times(kKeys, 1.0 / 8.0);
  std::vector<std::vector<Quat>> rot(kFigureJointCount);
  std::vector<V3> hips_t;
  for (int k = 0; k < kKeys; ++k) {
    const double phase = 2 * kPi * double(k % (kKeys - 1)) / double(kKeys - 1);
    const double s = std::sin(phase);
    // Legs: the left thigh is forward (negative about X) for s > 0 and swings forwards while
    // c > 0; its knee flexes most early in the swing (60 degrees at phase -pi/6) and stays almost
    // straight (5..8 degrees) from heel strike (phase pi/2) through the stance. The right leg is
    // half a cycle later.
    rot[kLeftUpLeg].push_back(rot_x(-30 * s));
    rot[kRightUpLeg].push_back(rot_x(30 * s));
    const double left_knee = 0.5 + 0.5 * std::cos(phase + kPi / 6), right_knee = 0.5 - 0.5 * std::cos(phase + kPi / 6);
    rot[kLeftLeg].push_back(rot_x(5 + 55 * left_knee * left_knee));
    rot[kRightLeg].push_back(rot_x(5 + 55 * right_knee * right_knee));
    // Arms hang 70 degrees down and swing opposite to the leg on their side.
    const double left_fwd = -20 * s, right_fwd = 20 * s;
    rot[kLeftArm].push_back(rot_x(-left_fwd) * rot_z(-70));
    rot[kRightArm].push_back(rot_x(-right_fwd) * rot_z(70));
    // Elbows bend forward (about the arm's own Y) 10..40 degrees, most when the arm is forward.
    rot[kLeftForeArm].push_back(rot_y(-(25 + 15 * left_fwd / 20)));
    rot[kRightForeArm].push_back(rot_y(25 + 15 * right_fwd / 20));
    // The pelvis turns with the forward leg, the chest against it.
    rot[kHips].push_back(rot_y(-4 * s));
    rot[kSpine1].push_back(rot_y(4 * s));
    rot[kSpine2].push_back(rot_y(3 * s));
    // Lowest in double support (phase pi/2, 3 pi/2).
    hips_t.push_back({0, 1.0 - 0.03 * (0.5 - 0.5 * std::cos(2 * phase)), 0});
  }
  AnimationClip clip;
  clip.name = "Walk";
  clip.channels.push_back(translation_channel(kHips, times, hips_t));
  for (uint32_t j = 0; j < kFigureJointCount; ++j)
    if (!rot[j].empty()) clip.channels.push_back(rotation_channel(j, times, rot[j]));
  return clip;
}

AnimationClip figure_crouch(const Skeleton& skeleton) {
  constexpr int kKeys = 17;  // every 1/8 s over 2 s
  const std::vector<float> times = key_times(kKeys, 1.0 / 8.0);
  std::vector<std::vector<Quat>> rot(kFigureJointCount);
  std::vector<V3> hips_t;
  const double kPelvisTilt = 30, kHipFlex = 90, kKneeFlex = 110, kSpineBend = 20;
  for (int k = 0; k < kKeys; ++k) {
    const int m = std::min(k, kKeys - 1 - k);
    const double sn = std::sin(kPi * 0.5 * double(m) / double((kKeys - 1) / 2));
    const double s = sn * sn;  // 0 -> 1 (t = 1 s) -> 0, easing in and out
    // The pelvis tilts forward; the hips flex 90 degrees relative to it, the knees 110, and the
    // ankles flex so that the soles stay level.
    const Quat hips = rot_x(kPelvisTilt * s);
    rot[kHips].push_back(hips);
    rot[kLeftUpLeg].push_back(rot_x(-kHipFlex * s));
    rot[kRightUpLeg].push_back(rot_x(-kHipFlex * s));
    rot[kLeftLeg].push_back(rot_x(kKneeFlex * s));
    rot[kRightLeg].push_back(rot_x(kKneeFlex * s));
    const double ankle = -(kPelvisTilt - kHipFlex + kKneeFlex) * s;
    rot[kLeftFoot].push_back(rot_x(ankle));
    rot[kRightFoot].push_back(rot_x(ankle));
    // The spine bends forward, the neck and head look up again.
    rot[kSpine].push_back(rot_x(0.5 * kSpineBend * s));
    rot[kSpine1].push_back(rot_x(0.5 * kSpineBend * s));
    rot[kNeck].push_back(rot_x(-15 * s));
    rot[kHead].push_back(rot_x(-15 * s));
    // Arms reach forward (about Y) and are raised back to level against the trunk's lean.
    const double lean = kPelvisTilt + kSpineBend;
    rot[kLeftArm].push_back(rot_x(-lean * s) * rot_y(-80 * s));
    rot[kRightArm].push_back(rot_x(-lean * s) * rot_y(80 * s));
    rot[kLeftForeArm].push_back(rot_y(-10 * s));
    rot[kRightForeArm].push_back(rot_y(10 * s));

    // Lower and shift the hips so that the ankles stay where they are in the rest pose.
    const double zero[3] = {0, 0, 0}, one[3] = {1, 1, 1};
    auto local = [&](uint32_t node, const Quat& q) {
      const double qq[4] = {q.x, q.y, q.z, q.w};
      return affine_from_trs(skeleton.nodes[node].rest.t, qq, one);
    };
    const Quat no_rotation;
    const double hips_q[4] = {hips.x, hips.y, hips.z, hips.w};
    const Affine3 hips_local = affine_from_trs(zero, hips_q, one);
    const Affine3 ankle_global = hips_local * local(kLeftUpLeg, rot[kLeftUpLeg].back()) *
                                 local(kLeftLeg, rot[kLeftLeg].back()) * local(kLeftFoot, no_rotation);
    const Affine3& rest_ankle = skeleton.rest_global(kLeftFoot);
    hips_t.push_back({rest_ankle.m[0][3] - ankle_global.m[0][3], rest_ankle.m[1][3] - ankle_global.m[1][3],
                      rest_ankle.m[2][3] - ankle_global.m[2][3]});
  }
  AnimationClip clip;
  clip.name = "Crouch";
  clip.channels.push_back(translation_channel(kHips, times, hips_t));
  for (uint32_t j = 0; j < kFigureJointCount; ++j)
    if (!rot[j].empty()) clip.channels.push_back(rotation_channel(j, times, rot[j]));
  return clip;
}

}  // namespace procedural
}  // namespace poselod
