// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <cmath>

#include "poselod/offline/pose_sampler.h"
#include "poselod/offline/rig_tables.h"
#include "procedural/procedural_rig.h"

using namespace poselod;

namespace {

Skeleton named_skeleton(const std::vector<std::string>& names) {
  // A chain is enough for naming tests: every joint 0.1 above the previous one.
  Skeleton s;
  Skin skin;
  for (size_t i = 0; i < names.size(); ++i) {
    SkeletonNode n;
    n.name = names[i];
    n.parent = int32_t(i) - 1;
    n.rest.t[1] = i ? 0.1 : 0.0;
    n.rest_matrix = n.rest.matrix();
    s.nodes.push_back(n);
    skin.joints.push_back(uint32_t(i));
    Affine3 ibm;
    ibm.m[1][3] = -0.1 * double(i);
    skin.inverse_bind.push_back(ibm);
  }
  s.skins.push_back(skin);
  REQUIRE(s.validate() == Status::kOk);
  s.finalize();
  return s;
}

}  // namespace

TEST_CASE("canonical_joint_name strips prefixes and case", "[build][rig]") {
  CHECK(canonical_joint_name("mixamorig:LeftUpLeg") == "leftupleg");
  CHECK(canonical_joint_name("DEF-thigh.L") == "thigh.l");
  CHECK(canonical_joint_name("calf_l") == "calf_l");
}

TEST_CASE("The humanoid table recognizes Mixamo, Rigify and Unreal rigs", "[build][rig]") {
  const std::vector<std::vector<std::string>> rigs = {
      {"mixamorig:Hips", "mixamorig:Spine", "mixamorig:LeftUpLeg", "mixamorig:LeftLeg", "mixamorig:RightUpLeg",
       "mixamorig:RightLeg", "mixamorig:LeftArm", "mixamorig:LeftForeArm", "mixamorig:RightArm", "mixamorig:RightForeArm"},
      {"DEF-spine", "DEF-spine.001", "DEF-thigh.L", "DEF-shin.L", "DEF-thigh.R", "DEF-shin.R", "DEF-upper_arm.L",
       "DEF-forearm.L", "DEF-upper_arm.R", "DEF-forearm.R", "DEF-thigh.L.001"},
      {"pelvis", "spine_01", "thigh_l", "calf_l", "thigh_r", "calf_r", "upperarm_l", "lowerarm_l", "upperarm_r",
       "lowerarm_r", "upperarm_twist_01_l"}};
  for (const auto& names : rigs) {
    CAPTURE(names[0]);
    const Skeleton s = named_skeleton(names);
    bool recognized = false;
    const PoseModel m = humanoid_pose_model(s, &recognized);
    CHECK(recognized);
    CHECK(m.joints[0].fixed());  // the root (hips / pelvis / rigify spine) stays
    CHECK(m.joints[3].flex.hi > 2.0);  // a knee bends far (140 degrees)
    CHECK(m.joints[3].flex.lo == 0.0);  // and one way only
    CHECK(m.joints[3].flex_toward == BodyDirection::kBack);
  }
  // The Rigify ".001" and Unreal twist bones only twist.
  const Skeleton r = named_skeleton(rigs[1]);
  CHECK_FALSE(humanoid_pose_model(r).joints[10].flex.varies());
  CHECK(humanoid_pose_model(r).joints[10].twist.varies());
}

TEST_CASE("Unknown rigs get the generic default", "[build][rig]") {
  const Skeleton s = named_skeleton({"b_Root", "b_Hip", "b_Tail01", "b_Tail02"});
  bool recognized = true;
  humanoid_pose_model(s, &recognized);
  CHECK_FALSE(recognized);
  const PoseModel g = generic_pose_model(s);
  CHECK(g.joints[0].fixed());
  for (size_t i = 1; i < 4; ++i) {
    CHECK(g.joints[i].cone_angle == Approx(30.0 * 3.14159265358979 / 180.0));
    CHECK(g.joints[i].twist.varies());
  }
}

TEST_CASE("Humanoid table poses of the figure bend knees back and elbows forward", "[build][rig]") {
  const ProceduralRig figure = make_figure(FigureOptions{16, 0});
  bool recognized = false;
  const PoseModel model = humanoid_pose_model(figure.skeleton, &recognized);
  REQUIRE(recognized);
  PoseSet set;
  PoseSamplerJob job;
  job.skeleton = &figure.skeleton;
  job.model = &model;
  job.model_pose_count = 64;
  job.out = &set;
  REQUIRE(job.run() == Status::kOk);
  const int32_t up = figure.skeleton.find("LeftUpLeg"), knee = figure.skeleton.find("LeftLeg"),
                foot = figure.skeleton.find("LeftFoot");
  const int32_t arm = figure.skeleton.find("LeftArm"), elbow = figure.skeleton.find("LeftForeArm"),
                hand = figure.skeleton.find("LeftHand");
  REQUIRE(foot >= 0);
  REQUIRE(hand >= 0);
  // Direction from joint a to joint b in pose p, with the parent's own rotation since bind undone,
  // so a hinge's direction is judged in the frame of the bone it hangs from.
  auto local_dir = [&](size_t p, int32_t parent, int32_t a, int32_t b, double out[3]) {
    const Affine3& g = set.global(p, size_t(parent));
    const Affine3& bind = figure.skeleton.bind_global(size_t(parent));
    double w[3];
    for (int i = 0; i < 3; ++i) w[i] = set.global(p, size_t(b)).m[i][3] - set.global(p, size_t(a)).m[i][3];
    bool ok = false;
    const Affine3 undo = bind * inverse(g, &ok);  // maps posed parent frame back to bind
    undo.apply_linear(w, out);
  };
  size_t knee_back = 0, elbow_forward = 0;
  for (size_t p = 0; p < set.pose_count; ++p) {
    double s[3], f[3];
    local_dir(p, up, knee, foot, s);  // the shin, seen from the thigh: swings back (-Z) or not at all
    knee_back += s[2] <= 1e-6;
    local_dir(p, arm, elbow, hand, f);  // the forearm, seen from the upper arm: swings forward (+Z)
    elbow_forward += f[2] >= -1e-6;
  }
  CHECK(knee_back == set.pose_count);
  CHECK(elbow_forward == set.pose_count);
}
