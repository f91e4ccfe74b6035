// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <tbb/task_arena.h>

#include <cmath>

#include "poselod/base/simd.h"
#include "poselod/offline/quadric_accumulate_job.h"
#include "poselod/offline/welded_mesh.h"
#include "procedural/procedural_rig.h"

using namespace poselod;

namespace {

QuadricAccumulateJob make_job(const WeldedMesh& w, const SkinningPoses* poses, std::vector<QuadricStreams>* out) {
  QuadricAccumulateJob job = QuadricAccumulateJob::from_welded(w);
  job.poses = poses;
  job.out = out;
  return job;
}

SkinningPoses uniform_poses(size_t joints, const std::vector<Affine3>& per_pose) {
  SkinningPoses p;
  p.pose_count = per_pose.size();
  p.joint_count = joints;
  p.matrices.resize(p.pose_count * joints * 12);
  for (size_t i = 0; i < per_pose.size(); ++i)
    for (size_t j = 0; j < joints; ++j) p.set_matrix(i, j, per_pose[i]);
  p.weights.assign(p.pose_count, 1.0 / double(p.pose_count));
  return p;
}

}  // namespace

TEST_CASE("QuadricAccumulateJob validates its inputs", "[build][quadric]") {
  const ProceduralRig leg = make_leg();
  const WeldedMesh w = weld_mesh(leg.mesh);
  const SkinningPoses bind = SkinningPoses::make_bind_pose(2);
  std::vector<QuadricStreams> out;
  QuadricAccumulateJob ok = make_job(w, &bind, &out);
  REQUIRE(ok.validate() == Status::kOk);
  QuadricAccumulateJob job = ok;
  job.poses = nullptr;
  CHECK(job.run() == Status::kInvalidArgument);
  CHECK(out.empty());  // nothing written on failure
  job = ok;
  job.x = span<const float>(w.x.data(), 3);
  CHECK(job.validate() == Status::kInvalidArgument);
  job = ok;
  std::vector<uint32_t> bad = w.triangle_points;
  bad[4] = uint32_t(w.point_count);
  job.triangles = bad;
  CHECK(job.validate() == Status::kInvalidArgument);
  job = ok;
  const SkinningPoses one_joint = SkinningPoses::make_bind_pose(1);
  job.poses = &one_joint;  // the leg uses joint 1
  CHECK(job.validate() == Status::kInvalidArgument);
  job = ok;
  job.out = nullptr;
  CHECK(job.validate() == Status::kInvalidArgument);
}

TEST_CASE("A mesh whose bones all move by one rigid motion gets the bind-pose quadrics", "[build][quadric]") {
  const ProceduralRig figure = make_figure(FigureOptions{32, 1});
  const WeldedMesh w = weld_mesh(figure.mesh);
  const size_t joints = figure.mesh.joint_count;
  const SkinningPoses bind = SkinningPoses::make_bind_pose(joints);
  const double axis[3] = {0.267261, 0.534522, 0.801784};
  Affine3 r1 = affine_rotation(axis, 1.1);
  r1.m[0][3] = 0.5, r1.m[1][3] = -2.0, r1.m[2][3] = 0.25;
  const double axis2[3] = {1, 0, 0};
  Affine3 r2 = affine_rotation(axis2, -2.0);
  r2.m[2][3] = 3.0;
  const SkinningPoses rigid = uniform_poses(joints, {r1, r2});

  std::vector<QuadricStreams> expected, got;
  REQUIRE(make_job(w, &bind, &expected).run() == Status::kOk);
  REQUIRE(make_job(w, &rigid, &got).run() == Status::kOk);
  size_t checked = 0;
  for (size_t p = 0; p < w.point_count; ++p) {
    const Quadric a = expected[0].load(p), b = got[0].load(p);
    const double scale = std::fabs(a.a00) + std::fabs(a.a11) + std::fabs(a.a22) + 1e-12;
    // Compare the error the two quadrics give at a few points near the vertex.
    for (double d : {-0.05, 0.02, 0.1}) {
      const double x = w.x[p] + d, y = w.y[p] - d, z = w.z[p] + 0.5 * d;
      CHECK(b.error(x, y, z) == Approx(a.error(x, y, z)).margin(2e-4 * scale));
      ++checked;
    }
    CHECK(b.w == Approx(a.w).epsilon(1e-4));
  }
  CHECK(checked > 1000);
}

TEST_CASE("Bending a joint raises the quadrics of points on the bend only", "[build][quadric]") {
  // The leg: straight in the bind pose, knee bent in the second pose.
  const ProceduralRig leg = make_leg();
  const WeldedMesh w = weld_mesh(leg.mesh);
  SkinningPoses poses = SkinningPoses::make_bind_pose(2);
  std::vector<QuadricStreams> bind_q, bent_q;
  REQUIRE(make_job(w, &poses, &bind_q).run() == Status::kOk);
  std::vector<NodeTrs> locals(2);
  locals[0] = leg.skeleton.nodes[0].rest;
  locals[1] = leg.skeleton.nodes[1].rest;
  const double s = std::sin(0.5 * 1.2), c = std::cos(0.5 * 1.2);
  locals[1].r[0] = s, locals[1].r[3] = c;  // knee bent 1.2 rad about +X
  std::vector<Affine3> l = {locals[0].matrix(), locals[1].matrix()}, g;
  leg.skeleton.globals_from_locals(l, &g);
  SkinningPoses bent;
  bent.pose_count = 1;
  bent.joint_count = 2;
  bent.matrices.resize(24);
  bent.weights = {1.0};
  for (size_t j = 0; j < 2; ++j) bent.set_matrix(0, j, g[j] * leg.skeleton.skins[0].inverse_bind[j]);
  REQUIRE(make_job(w, &bent, &bent_q).run() == Status::kOk);
  // Cost of moving each point 5 cm along the bone axis (Y). The tube tapers, so this costs a
  // little in the bind pose already; bending changes it only where the faces turn relative to
  // the point's own skinning transform: in the knee's blend band, not on the rigid parts.
  double rigid_change = 0, band_change = 0;
  for (size_t p = 0; p < w.point_count; ++p) {
    const Quadric qb = bind_q[0].load(p), qp = bent_q[0].load(p);
    const double eb = std::max(0.0, qb.error(w.x[p], w.y[p] + 0.05, w.z[p])) / qb.w;
    const double ep = std::max(0.0, qp.error(w.x[p], w.y[p] + 0.05, w.z[p])) / qp.w;
    const double dy = std::fabs(w.y[p] - 0.5);
    if (dy > 0.2 && dy < 0.4) rigid_change = std::max(rigid_change, std::fabs(ep - eb));
    if (dy < 0.1) band_change = std::max(band_change, ep - eb);
  }
  CAPTURE(rigid_change, band_change);
  CHECK(rigid_change < 1e-6);   // float round-off only (errors are squared metres)
  CHECK(band_change > 1e-4);    // a few millimetres of error per 5 cm slide
}

TEST_CASE("QuadricAccumulateJob: 1 and 2 threads agree bit for bit", "[build][quadric][determinism]") {
  const ProceduralRig figure = make_figure(FigureOptions{48, 1});
  const WeldedMesh w = weld_mesh(figure.mesh);
  std::vector<Affine3> per_pose;
  for (int i = 0; i < 6; ++i) {
    const double axis[3] = {0.0, 0.6, 0.8};
    per_pose.push_back(affine_rotation(axis, 0.3 * i));
  }
  SkinningPoses poses = uniform_poses(figure.mesh.joint_count, per_pose);
  // Make the poses non-rigid: bend one joint differently per pose.
  for (size_t i = 0; i < poses.pose_count; ++i) {
    const double axis[3] = {1, 0, 0};
    poses.set_matrix(i, 3, affine_rotation(axis, 0.2 * double(i)));
  }
  auto run = [&](int threads) {
    std::vector<QuadricStreams> out;
    tbb::task_arena arena(threads);
    arena.execute([&] { REQUIRE(make_job(w, &poses, &out).run() == Status::kOk); });
    return out;
  };
  const auto a = run(1), b = run(2);
  for (unsigned c = 0; c < kQuadricCoeffCount; ++c) CHECK(a[0].coeff[c] == b[0].coeff[c]);
}

TEST_CASE("Separate poses give each pose's own quadric", "[build][quadric]") {
  const ProceduralRig leg = make_leg();
  const WeldedMesh w = weld_mesh(leg.mesh);
  const SkinningPoses bind = SkinningPoses::make_bind_pose(2);
  const double axis[3] = {0, 0, 1};
  const SkinningPoses two = uniform_poses(2, {Affine3::identity(), affine_rotation(axis, 0.7)});
  std::vector<QuadricStreams> single, separate;
  REQUIRE(make_job(w, &bind, &single).run() == Status::kOk);
  QuadricAccumulateJob job = make_job(w, &two, &separate);
  job.separate_poses = true;
  REQUIRE(job.run() == Status::kOk);
  REQUIRE(separate.size() == 2);
  for (unsigned c = 0; c < kQuadricCoeffCount; ++c) CHECK(separate[0].coeff[c] == single[0].coeff[c]);
  // The rotated pose's quadric is in pose space: at the rotated point it gives the bind error.
  const Affine3 r = affine_rotation(axis, 0.7);
  for (size_t p = 0; p < w.point_count; p += 37) {
    const double v[3] = {w.x[p] + 0.01, w.y[p], w.z[p]};
    double rv[3];
    r.apply(v, rv);
    CHECK(separate[1].load(p).error(rv[0], rv[1], rv[2]) == Approx(single[0].load(p).error(v[0], v[1], v[2])).margin(1e-7));
  }
}
