// SPDX-License-Identifier: MIT
#pragma once

// The per-pose loops of the dsd cost (collapse_candidates.cpp), over blocks of kPoseLanes poses:
// each lane is one pose, computed term for term as the one-pose code computes it
// (SkinningPoses::blend, Quadric::error, Quadric::transformed(m).scaled(rho)), so callers that
// fold the lanes into their sums in pose order get the one-pose results bit for bit.
//
// Inputs, all in the engine's layouts:
//   lanes     the poses' skinning matrices, [joint][12][pose] doubles (pose_count poses);
//   qa, qb    two points' quadrics, [coefficient][pose] floats (pose_count per coefficient);
//   p0, n     the block: poses p0 .. p0 + n - 1, n <= kPoseLanes;
//   outputs   [row][lane] arrays of kPoseLanes, lanes >= n untouched.
//
// Two builds of the same code: the portable one (the x86-64 baseline, the reference the tests
// compare against) and, with POSELOD_AVX2_DISPATCH on x86-64 GCC or Clang, one compiled for
// AVX2 without FMA, so every lane does the same operations in the same order and rounds the same
// way. dsd_lanes() picks AVX2 when the CPU and the OS support it. Stateless and thread-safe.

#include <cstddef>

#include "poselod/offline/influences.h"
#include "poselod/offline/quadric.h"

namespace poselod {
namespace internal {

constexpr size_t kPoseLanes = 16;

struct DsdLanes {
  const char* name;  // "portable" or "avx2"
  // out[e][l] = sum_i weight_i * lanes[joint_i][e][p0 + l], from zero in influence order.
  void (*blend)(const double* lanes, size_t pose_count, const InfluenceSet& infl, size_t p0, size_t n,
                double out[12][kPoseLanes]);
  // The point w skinned by m[.][l] into pose p0 + l, and the error there of the summed quadric
  // qa + qb of that pose, clamped at 0 (e), with the summed weight (qw).
  void (*errors)(const double m[12][kPoseLanes], const double w[3], const float* qa, const float* qb,
                 size_t pose_count, size_t p0, size_t n, double e[kPoseLanes], double qw[kPoseLanes]);
  // rho[p0 + l] * M^T Q M for the summed quadric Q of pose p0 + l and M = m[.][l]:
  // out[coefficient][l].
  void (*pulled_back)(const float* qa, const float* qb, size_t pose_count, size_t p0, size_t n,
                      const double m[12][kPoseLanes], const double* rho, double out[kQuadricCoeffCount][kPoseLanes]);
};

const DsdLanes& dsd_lanes_portable();
// The AVX2 build, or null when it is not compiled in or this CPU cannot run it.
const DsdLanes* dsd_lanes_avx2();
// The AVX2 build when available, else the portable one.
const DsdLanes& dsd_lanes();

}  // namespace internal
}  // namespace poselod
