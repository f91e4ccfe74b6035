// SPDX-License-Identifier: MIT
// The dsd cost's per-pose lane loops, built twice from one body: portable and AVX2 (no FMA).
#include "internal/dsd_lanes.h"

#if defined(POSELOD_AVX2_DISPATCH) && (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define POSELOD_HAVE_AVX2_BUILD 1
#define POSELOD_AVX2 __attribute__((target("avx2")))
#else
#define POSELOD_HAVE_AVX2_BUILD 0
#endif

#if defined(__GNUC__) || defined(__clang__)
#define POSELOD_BODY inline __attribute__((always_inline))
#else
#define POSELOD_BODY inline
#endif

namespace poselod {
namespace internal {
namespace {

// The bodies, inlined into each build so each is compiled for that build's instruction set.

POSELOD_BODY void blend_body(const double* lanes, size_t pose_count, const InfluenceSet& infl, size_t p0, size_t n,
                             double out[12][kPoseLanes]) {
  if (infl.count == 0) {
    for (int e = 0; e < 12; ++e)
      for (size_t l = 0; l < n; ++l) out[e][l] = 0;
    return;
  }
  for (uint32_t i = 0; i < infl.count; ++i) {
    const double w = double(infl.weight[i]);
    const double* k = &lanes[size_t(infl.joint[i]) * 12 * pose_count + p0];
    for (int e = 0; e < 12; ++e) {
      const double* ke = k + size_t(e) * pose_count;
      if (i == 0) {
        for (size_t l = 0; l < n; ++l) out[e][l] = 0.0 + w * ke[l];  // as from a zeroed sum
      } else {
        for (size_t l = 0; l < n; ++l) out[e][l] += w * ke[l];
      }
    }
  }
}

POSELOD_BODY void errors_body(const double m[12][kPoseLanes], const double w[3], const float* qa, const float* qb,
                              size_t pose_count, size_t p0, size_t n, double e[kPoseLanes], double qw[kPoseLanes]) {
  for (size_t l = 0; l < n; ++l) {
    auto q = [&](unsigned c) { return double(qa[c * pose_count + p0 + l]) + qb[c * pose_count + p0 + l]; };
    const double x = m[0][l] * w[0] + m[1][l] * w[1] + m[2][l] * w[2] + m[3][l];
    const double y = m[4][l] * w[0] + m[5][l] * w[1] + m[6][l] * w[2] + m[7][l];
    const double z = m[8][l] * w[0] + m[9][l] * w[1] + m[10][l] * w[2] + m[11][l];
    // Quadric::error, term for term.
    const double ax = q(kA00) * x + q(kA01) * y + q(kA02) * z;
    const double ay = q(kA01) * x + q(kA11) * y + q(kA12) * z;
    const double az = q(kA02) * x + q(kA12) * y + q(kA22) * z;
    const double err = x * ax + y * ay + z * az + 2.0 * (q(kB0) * x + q(kB1) * y + q(kB2) * z) + q(kC);
    e[l] = 0.0 < err ? err : 0.0;  // std::max(0.0, err)
    qw[l] = q(kW);
  }
}

// Quadric::transformed(m).scaled(rho), term for term (the pose method's float kernel,
// quadric_kernels.h, computes the same pull-back in float for the accumulation).
POSELOD_BODY void pulled_back_body(const float* qa, const float* qb, size_t pose_count, size_t p0, size_t n,
                                   const double m[12][kPoseLanes], const double* rho,
                                   double out[kQuadricCoeffCount][kPoseLanes]) {
  for (size_t l = 0; l < n; ++l) {
    auto q = [&](unsigned c) { return double(qa[c * pose_count + p0 + l]) + qb[c * pose_count + p0 + l]; };
    const double a00 = q(kA00), a11 = q(kA11), a22 = q(kA22), a01 = q(kA01), a02 = q(kA02), a12 = q(kA12);
    const double b0 = q(kB0), b1 = q(kB1), b2 = q(kB2), c = q(kC), w = q(kW);
    const double r00 = m[0][l], r01 = m[1][l], r02 = m[2][l], t0 = m[3][l];
    const double r10 = m[4][l], r11 = m[5][l], r12 = m[6][l], t1 = m[7][l];
    const double r20 = m[8][l], r21 = m[9][l], r22 = m[10][l], t2 = m[11][l];
    // AR = A R
    const double ar00 = a00 * r00 + a01 * r10 + a02 * r20, ar01 = a00 * r01 + a01 * r11 + a02 * r21,
                 ar02 = a00 * r02 + a01 * r12 + a02 * r22;
    const double ar10 = a01 * r00 + a11 * r10 + a12 * r20, ar11 = a01 * r01 + a11 * r11 + a12 * r21,
                 ar12 = a01 * r02 + a11 * r12 + a12 * r22;
    const double ar20 = a02 * r00 + a12 * r10 + a22 * r20, ar21 = a02 * r01 + a12 * r11 + a22 * r21,
                 ar22 = a02 * r02 + a12 * r12 + a22 * r22;
    // R^T A R (the six unique entries)
    const double n00 = r00 * ar00 + r10 * ar10 + r20 * ar20, n11 = r01 * ar01 + r11 * ar11 + r21 * ar21,
                 n22 = r02 * ar02 + r12 * ar12 + r22 * ar22;
    const double n01 = r00 * ar01 + r10 * ar11 + r20 * ar21, n02 = r00 * ar02 + r10 * ar12 + r20 * ar22,
                 n12 = r01 * ar02 + r11 * ar12 + r21 * ar22;
    // A t + b
    const double atb0 = a00 * t0 + a01 * t1 + a02 * t2 + b0, atb1 = a01 * t0 + a11 * t1 + a12 * t2 + b1,
                 atb2 = a02 * t0 + a12 * t1 + a22 * t2 + b2;
    const double nb0 = r00 * atb0 + r10 * atb1 + r20 * atb2, nb1 = r01 * atb0 + r11 * atb1 + r21 * atb2,
                 nb2 = r02 * atb0 + r12 * atb1 + r22 * atb2;
    const double tat = t0 * (atb0 - b0) + t1 * (atb1 - b1) + t2 * (atb2 - b2);
    const double nc = tat + 2.0 * (b0 * t0 + b1 * t1 + b2 * t2) + c;
    const double s = rho[p0 + l];
    out[kA00][l] = n00 * s, out[kA11][l] = n11 * s, out[kA22][l] = n22 * s;
    out[kA01][l] = n01 * s, out[kA02][l] = n02 * s, out[kA12][l] = n12 * s;
    out[kB0][l] = nb0 * s, out[kB1][l] = nb1 * s, out[kB2][l] = nb2 * s;
    out[kC][l] = nc * s, out[kW][l] = w * s;
  }
}

void blend_portable(const double* lanes, size_t pose_count, const InfluenceSet& infl, size_t p0, size_t n,
                    double out[12][kPoseLanes]) {
  blend_body(lanes, pose_count, infl, p0, n, out);
}
void errors_portable(const double m[12][kPoseLanes], const double w[3], const float* qa, const float* qb,
                     size_t pose_count, size_t p0, size_t n, double e[kPoseLanes], double qw[kPoseLanes]) {
  errors_body(m, w, qa, qb, pose_count, p0, n, e, qw);
}
void pulled_back_portable(const float* qa, const float* qb, size_t pose_count, size_t p0, size_t n,
                          const double m[12][kPoseLanes], const double* rho, double out[kQuadricCoeffCount][kPoseLanes]) {
  pulled_back_body(qa, qb, pose_count, p0, n, m, rho, out);
}

#if POSELOD_HAVE_AVX2_BUILD
POSELOD_AVX2 void blend_avx2(const double* lanes, size_t pose_count, const InfluenceSet& infl, size_t p0, size_t n,
                             double out[12][kPoseLanes]) {
  blend_body(lanes, pose_count, infl, p0, n, out);
}
POSELOD_AVX2 void errors_avx2(const double m[12][kPoseLanes], const double w[3], const float* qa, const float* qb,
                              size_t pose_count, size_t p0, size_t n, double e[kPoseLanes], double qw[kPoseLanes]) {
  errors_body(m, w, qa, qb, pose_count, p0, n, e, qw);
}
POSELOD_AVX2 void pulled_back_avx2(const float* qa, const float* qb, size_t pose_count, size_t p0, size_t n,
                                   const double m[12][kPoseLanes], const double* rho,
                                   double out[kQuadricCoeffCount][kPoseLanes]) {
  pulled_back_body(qa, qb, pose_count, p0, n, m, rho, out);
}
#endif

}  // namespace

const DsdLanes& dsd_lanes_portable() {
  static const DsdLanes k{"portable", &blend_portable, &errors_portable, &pulled_back_portable};
  return k;
}

const DsdLanes* dsd_lanes_avx2() {
#if POSELOD_HAVE_AVX2_BUILD
  static const DsdLanes k{"avx2", &blend_avx2, &errors_avx2, &pulled_back_avx2};
  // libgcc / compiler-rt set the AVX2 bit only when the OS saves the AVX registers too.
  static const bool supported = __builtin_cpu_supports("avx2");
  return supported ? &k : nullptr;
#else
  return nullptr;
#endif
}

const DsdLanes& dsd_lanes() {
  const DsdLanes* avx2 = dsd_lanes_avx2();
  return avx2 ? *avx2 : dsd_lanes_portable();
}

}  // namespace internal
}  // namespace poselod
