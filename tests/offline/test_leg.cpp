// SPDX-License-Identifier: MIT
// The paper's leg (DeCoro & Rusinkiewicz 2005, figures 3 and 6): a tube whose knee bends 0..90
// degrees one way. The pose method must keep detail in the knee band, most on the inner side of
// the bend, and less on the rigid ends, than bind-pose QEM at the same triangle count, and be
// closer to the original in the bent pose.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <tuple>

#include "poselod/offline/pose_sampler.h"
#include "poselod/offline/simplify_job.h"
#include "procedural/procedural_rig.h"
#include "support/test_support.h"

using namespace poselod;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Counts {
  size_t band = 0, band_inner = 0, band_outer = 0, ends = 0;
};

// Points (unique positions) by region. The knee is at y = 0.5; the bend swings the shin to -Z,
// so the crease (the inner side of the bend) is at z < 0.
Counts count_regions(const SkinnedMesh& m) {
  std::set<std::tuple<float, float, float>> seen;
  Counts c;
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    if (!seen.insert({m.x[v], m.y[v], m.z[v]}).second) continue;
    const double dy = std::fabs(m.y[v] - 0.5);
    if (dy < 0.1) {
      ++c.band;
      if (m.z[v] < -0.02) ++c.band_inner;
      if (m.z[v] > 0.02) ++c.band_outer;
    } else if (dy > 0.3) {
      ++c.ends;
    }
  }
  return c;
}

}  // namespace

TEST_CASE("Leg: the pose method keeps the knee and beats bind-pose QEM in the bent pose", "[build][leg][paper]") {
  LegOptions lo;
  lo.rings = 60;
  lo.segments = 32;
  const ProceduralRig leg = make_leg(lo);
  // Knee flexion uniform in [0, 90] degrees, one way (backwards); the thigh stays.
  PoseModel model = fixed_pose_model(leg.skeleton);
  model.joints[1].flex = ParamDistribution::box(0.0, 0.5 * kPi);
  model.joints[1].flex_toward = BodyDirection::kBack;
  PoseSet set;
  PoseSamplerJob sampler;
  sampler.skeleton = &leg.skeleton;
  sampler.model = &model;
  sampler.model_pose_count = 16;
  sampler.out = &set;
  REQUIRE(sampler.run() == Status::kOk);
  const SkinningPoses poses = skinning_poses(leg.skeleton, 0, set);

  // The bent test pose: knee at 90 degrees (the end of the range) and at 45.
  std::vector<NodeTrs> locals = {leg.skeleton.nodes[0].rest, leg.skeleton.nodes[1].rest};
  auto bent = [&](double angle) {
    locals[1].r[0] = std::sin(0.5 * angle);
    locals[1].r[3] = std::cos(0.5 * angle);
    return test::pose_from_locals(leg.skeleton, locals);
  };
  const SkinningPoses bent90 = bent(0.5 * kPi), bent45 = bent(0.25 * kPi);

  for (Placement placement : {Placement::kOptimal, Placement::kSubset}) {
    CAPTURE(to_string(placement));
    SimplifyOptions o;
    o.placement = placement;
    o.target_triangle_count = leg.mesh.triangle_count() / 12;
    SkinnedMesh pose_out, static_out;
    SimplifyJob job;
    job.mesh = &leg.mesh;
    job.poses = &poses;
    job.options = o;
    job.out_mesh = &pose_out;
    REQUIRE(job.run() == Status::kOk);
    job.options.method = Method::kStatic;
    job.out_mesh = &static_out;
    REQUIRE(job.run() == Status::kOk);
    // Border collapses remove one triangle, interior ones two: the counts can differ by one.
    REQUIRE(pose_out.triangle_count() <= static_out.triangle_count() + 1);
    REQUIRE(static_out.triangle_count() <= pose_out.triangle_count() + 1);

    const Counts p = count_regions(pose_out), s = count_regions(static_out);
    CAPTURE(p.band, p.band_inner, p.band_outer, p.ends, s.band, s.band_inner, s.band_outer, s.ends);
    CHECK(p.band > s.band);
    CHECK(p.band_inner > p.band_outer);
    CHECK(p.ends < s.ends);

    for (const SkinningPoses* test_pose : {&bent90, &bent45}) {
      const std::vector<double> ref = test::skin(leg.mesh, *test_pose);
      const test::Distance dp =
          test::surface_distance(ref, leg.mesh.indices, test::skin(pose_out, *test_pose), pose_out.indices);
      const test::Distance ds =
          test::surface_distance(ref, leg.mesh.indices, test::skin(static_out, *test_pose), static_out.indices);
      CAPTURE(dp.hausdorff, dp.rms, ds.hausdorff, ds.rms);
      CHECK(dp.rms < ds.rms);
      CHECK(dp.hausdorff < ds.hausdorff);
    }
  }
}
