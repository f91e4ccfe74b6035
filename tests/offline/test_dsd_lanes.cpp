// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <cstring>
#include <random>
#include <vector>

#include "internal/collapse_math.h"
#include "internal/dsd_lanes.h"
#include "poselod/offline/skinning_poses.h"

using namespace poselod;
using namespace poselod::internal;

namespace {

// Random poses, two points' per-pose quadrics and influence sets: the inputs of the lane loops in
// the engine's layouts, with the one-pose code (SkinningPoses::blend, Quadric) as the reference.
struct LaneCase {
  static constexpr size_t kPoses = 21;  // one full block of lanes and a partial one
  static constexpr size_t kJoints = 6;
  SkinningPoses poses;
  std::vector<double> lanes;   // [joint][12][pose]
  std::vector<float> qa, qb;   // [coefficient][pose]
  std::vector<InfluenceSet> influences;

  explicit LaneCase(uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-2.0f, 2.0f), pos(0.0f, 1.0f);
    poses.pose_count = kPoses;
    poses.joint_count = kJoints;
    poses.matrices.resize(kPoses * kJoints * 12);
    for (float& m : poses.matrices) m = u(rng);
    poses.weights.assign(kPoses, 1.0 / double(kPoses));
    lanes.resize(kJoints * 12 * kPoses);
    for (size_t j = 0; j < kJoints; ++j)
      for (size_t p = 0; p < kPoses; ++p)
        for (int e = 0; e < 12; ++e) lanes[(j * 12 + size_t(e)) * kPoses + p] = double(poses.matrix(p, j)[e]);
    qa.resize(kQuadricCoeffCount * kPoses);
    qb.resize(kQuadricCoeffCount * kPoses);
    for (float& q : qa) q = u(rng);
    for (float& q : qb) q = u(rng);
    for (size_t p = 0; p < kPoses; ++p) qa[kW * kPoses + p] = pos(rng), qb[kW * kPoses + p] = pos(rng);
    for (uint32_t count = 0; count <= kMaxInfluences; ++count) {
      InfluenceSet s;
      s.count = count;
      for (uint32_t i = 0; i < count; ++i) s.joint[i] = uint16_t(rng() % kJoints), s.weight[i] = pos(rng);
      influences.push_back(s);
    }
  }
  // The summed quadric of pose p, as the engine's one-pose code built it.
  Quadric quadric(size_t p) const {
    float a[kQuadricCoeffCount], b[kQuadricCoeffCount];
    for (unsigned c = 0; c < kQuadricCoeffCount; ++c) a[c] = qa[c * kPoses + p], b[c] = qb[c * kPoses + p];
    return sum_quadrics(a, b);
  }
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// One build of the lane loops against the one-pose reference, bit for bit, on every block.
void check_against_reference(const DsdLanes& k, const LaneCase& c) {
  const double w[3] = {0.3, -1.25, 0.7};
  const size_t P = LaneCase::kPoses;
  for (const InfluenceSet& infl : c.influences) {
    for (size_t p0 = 0; p0 < P; p0 += kPoseLanes) {
      const size_t n = std::min(kPoseLanes, P - p0);
      double m[12][kPoseLanes], e[kPoseLanes], qw[kPoseLanes], pulled[kQuadricCoeffCount][kPoseLanes];
      k.blend(c.lanes.data(), P, infl, p0, n, m);
      k.errors(m, w, c.qa.data(), c.qb.data(), P, p0, n, e, qw);
      k.pulled_back(c.qa.data(), c.qb.data(), P, p0, n, m, c.poses.weights.data(), pulled);
      for (size_t l = 0; l < n; ++l) {
        CAPTURE(k.name, infl.count, p0 + l);
        double ref[12];
        c.poses.blend(p0 + l, infl.joint, infl.weight, infl.count, ref);
        for (int r = 0; r < 12; ++r) REQUIRE(same_bits(m[r][l], ref[r]));
        const Quadric q = c.quadric(p0 + l);
        const double x = ref[0] * w[0] + ref[1] * w[1] + ref[2] * w[2] + ref[3];
        const double y = ref[4] * w[0] + ref[5] * w[1] + ref[6] * w[2] + ref[7];
        const double z = ref[8] * w[0] + ref[9] * w[1] + ref[10] * w[2] + ref[11];
        REQUIRE(same_bits(e[l], std::max(0.0, q.error(x, y, z))));
        REQUIRE(same_bits(qw[l], q.w));
        Affine3 a;
        for (int r = 0; r < 12; ++r) a.m[r / 4][r % 4] = ref[r];
        const Quadric t = q.transformed(a).scaled(c.poses.weights[p0 + l]);
        const double expect[kQuadricCoeffCount] = {t.a00, t.a11, t.a22, t.a01, t.a02, t.a12, t.b0, t.b1, t.b2, t.c, t.w};
        for (unsigned co = 0; co < kQuadricCoeffCount; ++co) REQUIRE(same_bits(pulled[co][l], expect[co]));
      }
    }
  }
}

}  // namespace

TEST_CASE("The dsd lane loops equal the one-pose code bit for bit", "[build][simplify][dsd][simd]") {
  for (uint32_t seed : {1u, 2u, 3u}) {
    const LaneCase c(seed);
    check_against_reference(dsd_lanes_portable(), c);
    if (const DsdLanes* avx2 = dsd_lanes_avx2()) {
      check_against_reference(*avx2, c);
    } else {
      WARN("no AVX2 build or CPU: only the portable lane loops are checked");
    }
  }
  // The engine runs the AVX2 build where it can, the portable one elsewhere.
  CHECK(&dsd_lanes() == (dsd_lanes_avx2() ? dsd_lanes_avx2() : &dsd_lanes_portable()));
}
