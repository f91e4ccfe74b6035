// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "poselod/offline/pose_sampler.h"
#include "poselod/offline/rig_tables.h"
#include "procedural/procedural_rig.h"

using namespace poselod;

namespace {

constexpr double kPi = 3.14159265358979323846;

PoseSet sample(const ProceduralRig& rig, const PoseModel& model, size_t n, SamplerKind kind, uint64_t seed) {
  PoseSet set;
  PoseSamplerJob job;
  job.skeleton = &rig.skeleton;
  job.model = &model;
  job.model_pose_count = n;
  job.sampler = kind;
  job.seed = seed;
  job.out = &set;
  REQUIRE(job.run() == Status::kOk);
  return set;
}

// Knee angle of the leg in a pose: the angle between the shin's bone (world -Y at bind) and its
// posed direction; sign positive when the tip swings to -Z.
double knee_angle(const PoseSet& set, size_t pose) {
  const Affine3& g = set.global(pose, 1);
  const Affine3& root = set.global(pose, 0);
  bool ok = false;
  const Affine3 rel = inverse(root, &ok) * g;
  const double down[3] = {0, -1, 0};
  double d[3];
  rel.apply_linear(down, d);
  return std::atan2(-d[2], -d[1]);
}

}  // namespace

TEST_CASE("PoseSamplerJob validates its inputs", "[build][poses]") {
  const ProceduralRig leg = make_leg();
  PoseSet set;
  PoseSamplerJob job;
  std::string message;
  CHECK(job.validate(&message) == Status::kInvalidArgument);
  job.skeleton = &leg.skeleton;
  job.out = &set;
  job.model_pose_count = 4;
  CHECK(job.validate(&message) == Status::kInvalidArgument);  // no model
  job.model_pose_count = 0;
  job.clip_pose_count = 4;
  CHECK(job.validate(&message) == Status::kInvalidArgument);  // no clips
  PoseModel bad = fixed_pose_model(leg.skeleton);
  bad.joints[1].flex = ParamDistribution::box(1.0, 0.5);
  job.clip_pose_count = 0;
  job.model_pose_count = 4;
  job.model = &bad;
  CHECK(job.validate(&message) == Status::kInvalidArgument);
  bad.joints[1].flex = ParamDistribution::box(0.0, 1.0);
  bad.joints[1].side = ParamDistribution::box(-2.0, 0.0);  // beyond -90 degrees
  CHECK(job.validate(&message) == Status::kInvalidArgument);
}

TEST_CASE("Latin hypercube sampling puts one knee angle in each stratum", "[build][poses]") {
  const ProceduralRig leg = make_leg();
  PoseModel model = fixed_pose_model(leg.skeleton);
  model.joints[1].flex = ParamDistribution::box(0.0, 0.5 * kPi);
  model.joints[1].flex_toward = BodyDirection::kBack;
  const size_t n = 20;
  const PoseSet set = sample(leg, model, n, SamplerKind::kLatinHypercube, 5);
  REQUIRE(set.pose_count == n);
  std::vector<int> strata(n, 0);
  for (size_t p = 0; p < n; ++p) {
    const double a = knee_angle(set, p);
    REQUIRE(a >= -1e-9);
    REQUIRE(a <= 0.5 * kPi + 1e-9);
    ++strata[std::min(n - 1, size_t(a / (0.5 * kPi) * double(n)))];
    CHECK(set.weights[p] == Approx(1.0 / double(n)));
  }
  for (int c : strata) CHECK(c == 1);
}

TEST_CASE("A fixed non-zero angle poses the joint exactly", "[build][poses]") {
  const ProceduralRig leg = make_leg();
  PoseModel model = fixed_pose_model(leg.skeleton);
  model.joints[1].flex = ParamDistribution::fixed(0.7);
  model.joints[1].flex_toward = BodyDirection::kBack;
  const PoseSet set = sample(leg, model, 3, SamplerKind::kLatinHypercube, 1);
  for (size_t p = 0; p < 3; ++p) CHECK(knee_angle(set, p) == Approx(0.7));
}

TEST_CASE("Stratified sampling halves the first dimension", "[build][poses]") {
  const ProceduralRig leg = make_leg();
  PoseModel model = fixed_pose_model(leg.skeleton);
  model.joints[1].flex = ParamDistribution::box(0.0, 1.0);
  model.joints[1].flex_toward = BodyDirection::kBack;
  const PoseSet set = sample(leg, model, 16, SamplerKind::kStratified, 9);
  size_t low = 0;
  for (size_t p = 0; p < set.pose_count; ++p) low += knee_angle(set, p) < 0.5;
  CHECK(low == 8);
}

TEST_CASE("Pose sampling is deterministic and depends on the seed", "[build][poses][determinism]") {
  const ProceduralRig figure = make_figure(FigureOptions{16, 0});
  const PoseModel model = humanoid_pose_model(figure.skeleton);
  for (SamplerKind kind : {SamplerKind::kLatinHypercube, SamplerKind::kStratified, SamplerKind::kRandom}) {
    const PoseSet a = sample(figure, model, 12, kind, 1), b = sample(figure, model, 12, kind, 1),
                  c = sample(figure, model, 12, kind, 2);
    bool same = true, differs = false;
    for (size_t i = 0; i < a.globals.size(); ++i)
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 4; ++k) {
          same &= a.globals[i].m[r][k] == b.globals[i].m[r][k];
          differs |= a.globals[i].m[r][k] != c.globals[i].m[r][k];
        }
    CHECK(same);
    CHECK(differs);
  }
}

TEST_CASE("A box side range is sampled uniformly by solid angle", "[build][poses]") {
  const ProceduralRig leg = make_leg();
  PoseModel model = fixed_pose_model(leg.skeleton);
  model.joints[1].side = ParamDistribution::box(0.0, 0.5 * kPi);
  const size_t n = 40;
  const PoseSet set = sample(leg, model, n, SamplerKind::kLatinHypercube, 3);
  // sin(side) is uniform: one sample per stratum of sin.
  std::vector<int> strata(n, 0);
  for (size_t p = 0; p < n; ++p) {
    const Affine3& g = set.global(p, 1);
    const double down[3] = {0, -1, 0};
    double d[3];
    g.apply_linear(down, d);
    const double s = std::sqrt(d[0] * d[0] + d[2] * d[2]);  // sin of the angle from the bone
    ++strata[std::min(n - 1, size_t(s * double(n)))];
  }
  for (int c : strata) CHECK(c == 1);
}

TEST_CASE("Clip frames are sampled at stratified times and the bind pose can be weighted", "[build][poses]") {
  const ProceduralRig leg = make_leg();
  PoseSet set;
  PoseSamplerJob job;
  job.skeleton = &leg.skeleton;
  job.clips = {&leg.clips[0]};
  job.clip_pose_count = 8;
  job.bind_weight = 0.2;
  job.out = &set;
  REQUIRE(job.run() == Status::kOk);
  REQUIRE(set.pose_count == 9);
  CHECK(set.labels[0] == "bind");
  CHECK(set.weights[0] == Approx(0.2));
  CHECK(knee_angle(set, 0) == Approx(0.0).margin(1e-12));
  double max_angle = 0;
  for (size_t p = 1; p < 9; ++p) {
    CHECK(set.weights[p] == Approx(0.1));
    CHECK(set.labels[p].rfind("clip Bend @ ", 0) == 0);
    max_angle = std::max(max_angle, knee_angle(set, p));
  }
  CHECK(max_angle > 1.2);  // the clip reaches 90 degrees at t = 1 s
}

TEST_CASE("fit_pose_model recovers the knee's range from the clip", "[build][poses]") {
  const ProceduralRig leg = make_leg();
  BodyFrame body;
  const PoseModel fitted = fit_pose_model(leg.skeleton, {&leg.clips[0]}, body);
  const JointPoseSpec& knee = fitted.joints[1];
  // The clip flexes 0..90 degrees; the fitted box adds a 10% margin. The sign follows the
  // anatomical flex axis (forward by default), so the range is [-90, 0] backwards = [0, 90] back.
  const double lo = std::min(std::fabs(knee.flex.lo), std::fabs(knee.flex.hi));
  const double hi = std::max(std::fabs(knee.flex.lo), std::fabs(knee.flex.hi));
  CHECK(knee.flex.kind == DistributionKind::kBox);
  CHECK(hi == Approx(0.5 * kPi * 1.1).epsilon(0.02));
  CHECK(lo == Approx(0.5 * kPi * 0.1).margin(0.02));
  CHECK(knee.twist.kind == DistributionKind::kFixed);
  CHECK(fitted.joints[0].fixed());
  // Sampled at 30 frames, so the 90 degree peak at t = 1 s is seen to within a few degrees.
  CHECK(clip_motion_range(leg.skeleton, {&leg.clips[0]}) == Approx(0.5 * kPi).epsilon(0.05));
}
