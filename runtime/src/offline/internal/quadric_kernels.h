// SPDX-License-Identifier: MIT
#pragma once

// Scalar reference kernels of the quadric phase. Hot loops hoist raw pointers, keep branches and
// calls out of the body, and walk SoA streams so the compiler can vectorize them. Hand-written
// rather than GLM: GLM's vec3/mat4 are one point at a time (AoS), these run one lane per vertex
// (bench/vectorization-report lists the loops GCC vectorizes).

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "poselod/base/simd.h"
#include "poselod/offline/quadric.h"

namespace poselod {
namespace internal {

struct QuadricPtrs {
  float* c[kQuadricCoeffCount];
};
struct ConstQuadricPtrs {
  const float* c[kQuadricCoeffCount];
};

// Writes s * p p^T for the plane p = [a, b, c, d] into slot i of the 11 streams.
inline void store_plane(QuadricPtrs out, size_t i, float a, float b, float c, float d, float s) {
  out.c[kA00][i] = s * a * a; out.c[kA11][i] = s * b * b; out.c[kA22][i] = s * c * c;
  out.c[kA01][i] = s * a * b; out.c[kA02][i] = s * a * c; out.c[kA12][i] = s * b * c;
  out.c[kB0][i] = s * a * d;  out.c[kB1][i] = s * b * d;  out.c[kB2][i] = s * c * d;
  out.c[kC][i] = s * d * d;   out.c[kW][i] = s;
}

// Blended skinning matrix M_v = sum_s w_s K[j_s] of points [0, n) into 12 SoA streams `m`
// (row-major 3x4 entries). `K` holds 12 floats per joint. kSlots is 4 or 8. Point by point, so
// each joint's 12 floats are read contiguously (the 12-wide sums vectorize without gathers);
// the slots are summed in order, as a per-stream loop would.
template <int kSlots>
inline void blend_matrices(size_t n, const uint16_t* const* joints, const float* const* weights, const float* K,
                           float* const* m) {
  const uint16_t* js[kSlots];
  const float* ws[kSlots];
  for (int s = 0; s < kSlots; ++s) {
    js[s] = joints[s];
    ws[s] = weights[s];
  }
  for (size_t i = 0; i < n; ++i) {
    float acc[12] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    for (int s = 0; s < kSlots; ++s) {
      const float w = ws[s][i];
      const float* POSELOD_RESTRICT k = K + size_t(js[s][i]) * 12;
      for (int e = 0; e < 12; ++e) acc[e] += w * k[e];
    }
    for (int e = 0; e < 12; ++e) m[e][i] = acc[e];
  }
}

// Skinned positions p' = M p for points [0, n).
inline void apply_matrices(size_t n, const float* const* m, const float* POSELOD_RESTRICT x,
                           const float* POSELOD_RESTRICT y, const float* POSELOD_RESTRICT z,
                           float* POSELOD_RESTRICT px, float* POSELOD_RESTRICT py, float* POSELOD_RESTRICT pz) {
  const float *m0 = m[0], *m1 = m[1], *m2 = m[2], *m3 = m[3], *m4 = m[4], *m5 = m[5];
  const float *m6 = m[6], *m7 = m[7], *m8 = m[8], *m9 = m[9], *m10 = m[10], *m11 = m[11];
  for (size_t i = 0; i < n; ++i) {
    const float a = x[i], b = y[i], c = z[i];
    px[i] = m0[i] * a + m1[i] * b + m2[i] * c + m3[i];
    py[i] = m4[i] * a + m5[i] * b + m6[i] * c + m7[i];
    pz[i] = m8[i] * a + m9[i] * b + m10[i] * c + m11[i];
  }
}

// Area-weighted plane quadric of triangles [begin, end) from posed positions; a degenerate
// triangle gets a zero quadric.
inline void face_quadrics(size_t begin, size_t end, const uint32_t* POSELOD_RESTRICT tri,
                          const float* POSELOD_RESTRICT px, const float* POSELOD_RESTRICT py,
                          const float* POSELOD_RESTRICT pz, QuadricPtrs out) {
  for (size_t f = begin; f < end; ++f) {
    const uint32_t i0 = tri[f * 3], i1 = tri[f * 3 + 1], i2 = tri[f * 3 + 2];
    const float ax = px[i0], ay = py[i0], az = pz[i0];
    const float e1x = px[i1] - ax, e1y = py[i1] - ay, e1z = pz[i1] - az;
    const float e2x = px[i2] - ax, e2y = py[i2] - ay, e2z = pz[i2] - az;
    const float nx = e1y * e2z - e1z * e2y, ny = e1z * e2x - e1x * e2z, nz = e1x * e2y - e1y * e2x;
    const float len = std::sqrt(nx * nx + ny * ny + nz * nz);
    const float inv = len > 0.0f ? 1.0f / len : 0.0f;
    const float a = nx * inv, b = ny * inv, c = nz * inv;
    const float d = -(a * ax + b * ay + c * az);
    const float s = 0.5f * len;
    store_plane(out, f, a, b, c, d, s);
  }
}

// QSlim border constraint: the plane through the border edge a->b perpendicular to its triangle,
// weighted by `weight` * |b - a|^2 (so it scales like an area).
inline void border_quadrics(size_t begin, size_t end, const uint32_t* POSELOD_RESTRICT edges,
                            const uint32_t* POSELOD_RESTRICT edge_tri, const uint32_t* POSELOD_RESTRICT tri,
                            const float* POSELOD_RESTRICT px, const float* POSELOD_RESTRICT py,
                            const float* POSELOD_RESTRICT pz, float weight, QuadricPtrs out) {
  for (size_t e = begin; e < end; ++e) {
    const uint32_t a = edges[e * 2], b = edges[e * 2 + 1], t = edge_tri[e];
    const uint32_t i0 = tri[t * 3], i1 = tri[t * 3 + 1], i2 = tri[t * 3 + 2];
    const float e1x = px[i1] - px[i0], e1y = py[i1] - py[i0], e1z = pz[i1] - pz[i0];
    const float e2x = px[i2] - px[i0], e2y = py[i2] - py[i0], e2z = pz[i2] - pz[i0];
    const float nx = e1y * e2z - e1z * e2y, ny = e1z * e2x - e1x * e2z, nz = e1x * e2y - e1y * e2x;
    const float ex = px[b] - px[a], ey = py[b] - py[a], ez = pz[b] - pz[a];
    // m = e x n lies in the triangle's plane, perpendicular to the edge.
    const float mx = ey * nz - ez * ny, my = ez * nx - ex * nz, mz = ex * ny - ey * nx;
    const float len = std::sqrt(mx * mx + my * my + mz * mz);
    const float inv = len > 0.0f ? 1.0f / len : 0.0f;
    const float na = mx * inv, nb = my * inv, nc = mz * inv;
    const float d = -(na * px[a] + nb * py[a] + nc * pz[a]);
    const float s = len > 0.0f ? weight * (ex * ex + ey * ey + ez * ez) : 0.0f;
    store_plane(out, e, na, nb, nc, d, s);
  }
}

// Fold plane of the interior edge a-b between triangles t1 and t2: through the edge, normal
// e x (n1 - n2), weighted by `weight` * |n1 - n2|^2 / 4 * |e|^2 (sin^2 of half the dihedral turn).
inline void fold_quadrics(size_t begin, size_t end, const uint32_t* POSELOD_RESTRICT edges,
                          const uint32_t* POSELOD_RESTRICT edge_tris, const uint32_t* POSELOD_RESTRICT tri,
                          const float* POSELOD_RESTRICT px, const float* POSELOD_RESTRICT py,
                          const float* POSELOD_RESTRICT pz, float weight, QuadricPtrs out) {
  for (size_t e = begin; e < end; ++e) {
    const uint32_t a = edges[e * 2], b = edges[e * 2 + 1];
    float n[2][3];
    for (int s = 0; s < 2; ++s) {
      const uint32_t t = edge_tris[e * 2 + s];
      const uint32_t i0 = tri[t * 3], i1 = tri[t * 3 + 1], i2 = tri[t * 3 + 2];
      const float e1x = px[i1] - px[i0], e1y = py[i1] - py[i0], e1z = pz[i1] - pz[i0];
      const float e2x = px[i2] - px[i0], e2y = py[i2] - py[i0], e2z = pz[i2] - pz[i0];
      const float nx = e1y * e2z - e1z * e2y, ny = e1z * e2x - e1x * e2z, nz = e1x * e2y - e1y * e2x;
      const float len = std::sqrt(nx * nx + ny * ny + nz * nz);
      const float inv = len > 0.0f ? 1.0f / len : 0.0f;
      n[s][0] = nx * inv;
      n[s][1] = ny * inv;
      n[s][2] = nz * inv;
    }
    const float dx = n[0][0] - n[1][0], dy = n[0][1] - n[1][1], dz = n[0][2] - n[1][2];
    const float ex = px[b] - px[a], ey = py[b] - py[a], ez = pz[b] - pz[a];
    const float mx = ey * dz - ez * dy, my = ez * dx - ex * dz, mz = ex * dy - ey * dx;
    const float len = std::sqrt(mx * mx + my * my + mz * mz);
    const float inv = len > 0.0f ? 1.0f / len : 0.0f;
    const float na = mx * inv, nb = my * inv, nc = mz * inv;
    const float d = -(na * px[a] + nb * py[a] + nc * pz[a]);
    const float s = len > 0.0f ? weight * 0.25f * (dx * dx + dy * dy + dz * dz) * (ex * ex + ey * ey + ez * ez) : 0.0f;
    store_plane(out, e, na, nb, nc, d, s);
  }
}

// Sum of the quadrics listed by a CSR row into block-local SoA `q` at slot i.
inline void gather_row(size_t i, const uint32_t* POSELOD_RESTRICT offsets, const uint32_t* POSELOD_RESTRICT list,
                       size_t row, ConstQuadricPtrs src, float* const* q) {
  float acc[kQuadricCoeffCount] = {};
  for (uint32_t k = offsets[row]; k < offsets[row + 1]; ++k) {
    const uint32_t f = list[k];
    for (unsigned c = 0; c < kQuadricCoeffCount; ++c) acc[c] += src.c[c][f];
  }
  for (unsigned c = 0; c < kQuadricCoeffCount; ++c) q[c][i] += acc[c];
}

// out += rho * M^T Q M for n points, all streams SoA (block-local q and m, global out at `base`).
inline void pullback_accumulate(size_t n, const float* const* q, const float* const* m, float rho, QuadricPtrs out,
                                size_t base) {
  // Every stream in its own restrict pointer, so the loop vectorizes across points.
  const float *POSELOD_RESTRICT qa00 = q[kA00], *POSELOD_RESTRICT qa11 = q[kA11], *POSELOD_RESTRICT qa22 = q[kA22];
  const float *POSELOD_RESTRICT qa01 = q[kA01], *POSELOD_RESTRICT qa02 = q[kA02], *POSELOD_RESTRICT qa12 = q[kA12];
  const float *POSELOD_RESTRICT qb0 = q[kB0], *POSELOD_RESTRICT qb1 = q[kB1], *POSELOD_RESTRICT qb2 = q[kB2];
  const float *POSELOD_RESTRICT qc = q[kC], *POSELOD_RESTRICT qw = q[kW];
  const float *POSELOD_RESTRICT m0 = m[0], *POSELOD_RESTRICT m1 = m[1], *POSELOD_RESTRICT m2 = m[2];
  const float *POSELOD_RESTRICT m3 = m[3], *POSELOD_RESTRICT m4 = m[4], *POSELOD_RESTRICT m5 = m[5];
  const float *POSELOD_RESTRICT m6 = m[6], *POSELOD_RESTRICT m7 = m[7], *POSELOD_RESTRICT m8 = m[8];
  const float *POSELOD_RESTRICT m9 = m[9], *POSELOD_RESTRICT m10 = m[10], *POSELOD_RESTRICT m11 = m[11];
  float *POSELOD_RESTRICT o00 = out.c[kA00] + base, *POSELOD_RESTRICT o11 = out.c[kA11] + base;
  float *POSELOD_RESTRICT o22 = out.c[kA22] + base, *POSELOD_RESTRICT o01 = out.c[kA01] + base;
  float *POSELOD_RESTRICT o02 = out.c[kA02] + base, *POSELOD_RESTRICT o12 = out.c[kA12] + base;
  float *POSELOD_RESTRICT ob0 = out.c[kB0] + base, *POSELOD_RESTRICT ob1 = out.c[kB1] + base;
  float *POSELOD_RESTRICT ob2 = out.c[kB2] + base, *POSELOD_RESTRICT oc = out.c[kC] + base;
  float *POSELOD_RESTRICT ow = out.c[kW] + base;
  POSELOD_INDEPENDENT_ITERATIONS
  for (size_t i = 0; i < n; ++i) {
    const float A00 = qa00[i], A11 = qa11[i], A22 = qa22[i];
    const float A01 = qa01[i], A02 = qa02[i], A12 = qa12[i];
    const float B0 = qb0[i], B1 = qb1[i], B2 = qb2[i], C = qc[i], W = qw[i];
    const float r00 = m0[i], r01 = m1[i], r02 = m2[i], t0 = m3[i];
    const float r10 = m4[i], r11 = m5[i], r12 = m6[i], t1 = m7[i];
    const float r20 = m8[i], r21 = m9[i], r22 = m10[i], t2 = m11[i];
    // AR = A * R
    const float ar00 = A00 * r00 + A01 * r10 + A02 * r20, ar01 = A00 * r01 + A01 * r11 + A02 * r21,
                ar02 = A00 * r02 + A01 * r12 + A02 * r22;
    const float ar10 = A01 * r00 + A11 * r10 + A12 * r20, ar11 = A01 * r01 + A11 * r11 + A12 * r21,
                ar12 = A01 * r02 + A11 * r12 + A12 * r22;
    const float ar20 = A02 * r00 + A12 * r10 + A22 * r20, ar21 = A02 * r01 + A12 * r11 + A22 * r21,
                ar22 = A02 * r02 + A12 * r12 + A22 * r22;
    // R^T A R (symmetric)
    const float s00 = r00 * ar00 + r10 * ar10 + r20 * ar20;
    const float s11 = r01 * ar01 + r11 * ar11 + r21 * ar21;
    const float s22 = r02 * ar02 + r12 * ar12 + r22 * ar22;
    const float s01 = r00 * ar01 + r10 * ar11 + r20 * ar21;
    const float s02 = r00 * ar02 + r10 * ar12 + r20 * ar22;
    const float s12 = r01 * ar02 + r11 * ar12 + r21 * ar22;
    // A t and A t + b
    const float at0 = A00 * t0 + A01 * t1 + A02 * t2, at1 = A01 * t0 + A11 * t1 + A12 * t2,
                at2 = A02 * t0 + A12 * t1 + A22 * t2;
    const float g0 = at0 + B0, g1 = at1 + B1, g2 = at2 + B2;
    const float nb0 = r00 * g0 + r10 * g1 + r20 * g2;
    const float nb1 = r01 * g0 + r11 * g1 + r21 * g2;
    const float nb2 = r02 * g0 + r12 * g1 + r22 * g2;
    const float nc = t0 * at0 + t1 * at1 + t2 * at2 + 2.0f * (B0 * t0 + B1 * t1 + B2 * t2) + C;
    o00[i] += rho * s00; o11[i] += rho * s11; o22[i] += rho * s22;
    o01[i] += rho * s01; o02[i] += rho * s02; o12[i] += rho * s12;
    ob0[i] += rho * nb0; ob1[i] += rho * nb1; ob2[i] += rho * nb2;
    oc[i] += rho * nc;   ow[i] += rho * W;
  }
}

}  // namespace internal
}  // namespace poselod
