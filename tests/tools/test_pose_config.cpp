// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <cmath>

#include <nlohmann/json.hpp>

#include "poses/pose_config.h"
#include "poselod/offline/rig_tables.h"
#include "procedural/procedural_gltf.h"
#include "support/test_support.h"

using namespace poselod;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}

TEST_CASE("glob_match handles * and ?", "[tools][pose-config]") {
  CHECK(glob_match("*LeftLeg", "mixamorig:LeftLeg"));
  CHECK(glob_match("Left*", "LeftUpLeg"));
  CHECK(glob_match("Spine?", "Spine1"));
  CHECK_FALSE(glob_match("Spine?", "Spine"));
  CHECK(glob_match("*", ""));
  CHECK(glob_match("a*b*c", "axxbyyc"));
  CHECK_FALSE(glob_match("a*b*c", "axxbyy"));
  CHECK_FALSE(glob_match("leftleg", "LeftLeg"));  // case-sensitive
}

TEST_CASE("Pose configs parse, apply by pattern and the last match wins", "[tools][pose-config]") {
  const std::string dir = test::temp_dir("pose_config");
  test::write_file(dir + "/c.json", R"({
    "source": "table",
    "default": {"cone": 10},
    "joints": [
      {"match": "Left*", "flex": [0, 60], "toward": "back", "twist": 5},
      {"match": "LeftLeg", "flex": {"mean": 30, "sigma": 10, "limits": [0, 90]}},
      {"match": "Head", "fixed": true},
      {"match": "Hips", "translate": {"y": [-0.05, 0.05]}, "scale": {"x": [0.9, 1.1]}}
    ]})");
  PoseConfig config;
  std::string error;
  REQUIRE(load_pose_config(dir + "/c.json", &config, &error));
  CHECK(config.source == "table");
  const ProceduralRig figure = make_figure(FigureOptions{16, 0});
  PoseModel model = humanoid_pose_model(figure.skeleton);
  const size_t matched = apply_pose_config(config, figure.skeleton, &model);
  CHECK(matched == 11);  // 10 Left* joints and Head... and Hips
  const JointPoseSpec& knee = model.joints[size_t(figure.skeleton.find("LeftLeg"))];
  CHECK(knee.flex.kind == DistributionKind::kGaussian);
  CHECK(knee.flex.mean == Approx(30 * kDeg));
  CHECK(knee.flex.hi == Approx(90 * kDeg));
  const JointPoseSpec& arm = model.joints[size_t(figure.skeleton.find("LeftArm"))];
  CHECK(arm.flex.hi == Approx(60 * kDeg));
  CHECK(arm.flex_toward == BodyDirection::kBack);
  CHECK(arm.twist.kind == DistributionKind::kFixed);
  CHECK(model.joints[size_t(figure.skeleton.find("Head"))].fixed());
  CHECK(model.joints[size_t(figure.skeleton.find("RightArm"))].cone_angle == Approx(10 * kDeg));  // default
  const JointPoseSpec& hips = model.joints[size_t(figure.skeleton.find("Hips"))];
  CHECK(hips.translates());
  CHECK(hips.scales());
  CHECK(model.validate(figure.skeleton) == Status::kOk);
}

TEST_CASE("Pose config errors name the file and the field", "[tools][pose-config]") {
  const std::string dir = test::temp_dir("pose_config_bad");
  const std::vector<std::pair<const char*, const char*>> bad = {
      {"[1, 2]", "not a JSON object"},
      {"{\"joints\": [{\"flex\": [0, 1]}]}", "match"},
      {"{\"joints\": [{\"match\": \"*\", \"flex\": [10, 0]}]}", "lo <= hi"},
      {"{\"joints\": [{\"match\": \"*\", \"toward\": \"sideways\"}]}", "forward, back"},
      {"{\"joints\": [{\"match\": \"*\", \"side\": [-120, 0]}]}", "[-90, 90]"},
      {"{\"joints\": [{\"match\": \"*\", \"wobble\": 3}]}", "unknown field"},
      {"{\"colour\": 3}", "unknown field"},
      {"{\"joints\": [{\"match\": \"*\", \"scale\": {\"x\": [0, 2]}}]}", "positive"},
  };
  for (const auto& b : bad) {
    CAPTURE(b.first);
    test::write_file(dir + "/c.json", b.first);
    PoseConfig config;
    std::string error;
    CHECK_FALSE(load_pose_config(dir + "/c.json", &config, &error));
    CHECK(error.find(dir + "/c.json") == 0);
    CHECK(error.find(b.second) != std::string::npos);
  }
}

TEST_CASE("bake uses a pose config", "[tools][pose-config][bake]") {
  const std::string dir = test::temp_dir("pose_config_bake");
  std::string error;
  REQUIRE(write_rig_gltf(make_leg(), dir + "/leg.glb", &error));
  test::write_file(dir + "/c.json", R"({"source": "table", "joints": [{"match": "Shin", "flex": [0, 90], "toward": "back"}]})");
  std::string output;
  REQUIRE(test::run_poselod({"bake", dir + "/leg.glb", "-o", dir + "/out.glb", "--ratio", "0.2", "--pose-config",
                             dir + "/c.json", "--report", dir + "/r.json"},
                            &output) == 0);
  const nlohmann::json r = nlohmann::json::parse(test::read_file(dir + "/r.json"));
  CHECK(r["poses"]["source"] == "table");
  CHECK(r["poses"]["description"].get<std::string>().find("pose config (1 joints matched)") != std::string::npos);
  test::write_file(dir + "/bad.json", "{");
  CHECK(test::run_poselod({"bake", dir + "/leg.glb", "-o", dir + "/out2.glb", "--pose-config", dir + "/bad.json"}, &output) == 1);
  CHECK(output.find("bad.json") != std::string::npos);
  CHECK_FALSE(test::file_exists(dir + "/out2.glb"));
}
