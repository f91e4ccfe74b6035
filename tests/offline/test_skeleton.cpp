// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <cmath>

#include "poselod/offline/animation_clip.h"
#include "poselod/offline/skeleton.h"

using namespace poselod;

namespace {

Skeleton chain(size_t n) {
  Skeleton s;
  Skin skin;
  for (size_t i = 0; i < n; ++i) {
    SkeletonNode node;
    node.name = "j" + std::to_string(i);
    node.parent = int32_t(i) - 1;
    node.rest.t[1] = 1.0;
    node.rest.r[2] = std::sin(0.1), node.rest.r[3] = std::cos(0.1);
    node.rest_matrix = node.rest.matrix();
    s.nodes.push_back(node);
    skin.joints.push_back(uint32_t(i));
  }
  s.skins.push_back(skin);
  return s;
}

}  // namespace

TEST_CASE("Skeleton bind locals compose back to the bind pose, also when rest differs", "[build][skeleton]") {
  Skeleton s = chain(5);
  // Bind pose: a straight chain along +X, unlike the bent rest pose.
  for (size_t i = 0; i < 5; ++i) {
    Affine3 g;
    g.m[0][3] = double(i);
    s.skins[0].inverse_bind.push_back(inverse(g));
  }
  REQUIRE(s.validate() == Status::kOk);
  s.finalize();
  std::vector<Affine3> locals(5), globals;
  for (size_t i = 0; i < 5; ++i) locals[i] = s.bind_local(i);
  s.globals_from_locals(locals, &globals);
  for (size_t i = 0; i < 5; ++i) {
    const Affine3 k = globals[i] * s.skins[0].inverse_bind[i];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) CHECK(k.m[r][c] == Approx(r == c ? 1.0 : 0.0).margin(1e-12));
  }
}

TEST_CASE("Skeleton::validate finds cycles, bad parents and bad inverse bind matrices", "[build][skeleton]") {
  Skeleton s = chain(4);
  s.skins[0].inverse_bind.assign(4, Affine3::identity());
  REQUIRE(s.validate() == Status::kOk);
  Skeleton cycle = s;
  cycle.nodes[0].parent = 3;
  std::string message;
  CHECK(cycle.validate(&message) == Status::kInvalidArgument);
  CHECK(message.find("cycle") != std::string::npos);
  Skeleton bad_parent = s;
  bad_parent.nodes[2].parent = 9;
  CHECK(bad_parent.validate() == Status::kInvalidArgument);
  Skeleton singular = s;
  singular.skins[0].inverse_bind[1].m[0][0] = 0, singular.skins[0].inverse_bind[1].m[1][1] = 0;
  CHECK(singular.validate(&message) == Status::kInvalidArgument);
  Skeleton missing = s;
  missing.skins[0].inverse_bind.pop_back();
  CHECK(missing.validate() == Status::kInvalidArgument);
  // A deep chain validates quickly (linear time).
  Skeleton deep = chain(100000);
  deep.skins[0].inverse_bind.assign(100000, Affine3::identity());
  CHECK(deep.validate() == Status::kOk);
}

TEST_CASE("AnimationClip samples linear, step and cubic channels", "[build][clip]") {
  Skeleton s = chain(1);
  s.skins[0].inverse_bind.assign(1, Affine3::identity());
  s.finalize();
  AnimationClip clip;
  clip.name = "test";
  AnimationChannel t;
  t.node = 0;
  t.path = ChannelPath::kTranslation;
  t.times = {0, 1};
  t.values = {0, 0, 0, 2, 4, 6};
  clip.channels.push_back(t);
  AnimationChannel r;
  r.node = 0;
  r.path = ChannelPath::kRotation;
  r.times = {0, 2};
  r.values = {0, 0, 0, 1, 0, 0, 1, 0};  // 0 -> 180 degrees about Z
  clip.channels.push_back(r);
  REQUIRE(clip.validate(s) == Status::kOk);
  CHECK(clip.duration() == 2.0);
  std::vector<NodeTrs> trs;
  clip.sample(s, 0.5, &trs);
  CHECK(trs[0].t[0] == Approx(1.0));
  CHECK(trs[0].t[2] == Approx(3.0));
  // Half way through the rotation: 90 degrees about Z (slerp, not lerp).
  clip.sample(s, 1.0, &trs);
  CHECK(trs[0].r[2] == Approx(std::sqrt(0.5)));
  CHECK(trs[0].r[3] == Approx(std::sqrt(0.5)));
  CHECK(trs[0].t[0] == Approx(2.0));  // clamped after the last key
  clip.channels[0].interpolation = Interpolation::kStep;
  clip.sample(s, 0.9, &trs);
  CHECK(trs[0].t[0] == 0.0);
  // Cubic spline with zero tangents eases in and out: at u = 0.25 the value is 0.15625 of the way.
  AnimationChannel c = t;
  c.interpolation = Interpolation::kCubicSpline;
  c.values = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 8, 0, 0, 0, 0, 0};
  clip.channels = {c};
  REQUIRE(clip.validate(s) == Status::kOk);
  clip.sample(s, 0.25, &trs);
  CHECK(trs[0].t[0] == Approx(8 * 0.15625));
  clip.channels[0].values.pop_back();
  std::string message;
  CHECK(clip.validate(s, &message) == Status::kInvalidArgument);
  CHECK(message.find("values") != std::string::npos);
}
