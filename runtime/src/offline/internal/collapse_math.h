// SPDX-License-Identifier: MIT
#pragma once

// Small double-precision helpers of the collapse engine's files (points as double[3]).

#include <cmath>

#include "poselod/offline/quadric.h"

namespace poselod {
namespace internal {

// Unnormalized normal of triangle a, b, c.
inline void cross(const double a[3], const double b[3], const double c[3], double n[3]) {
  const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  n[0] = e1[1] * e2[2] - e1[2] * e2[1];
  n[1] = e1[2] * e2[0] - e1[0] * e2[2];
  n[2] = e1[0] * e2[1] - e1[1] * e2[0];
}

inline double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

inline double distance(const double a[3], const double b[3]) {
  const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  return std::sqrt(dot3(d, d));
}

// Sum of two stored quadrics (kQuadricCoeffCount floats each) in double precision.
inline Quadric sum_quadrics(const float* a, const float* b) {
  Quadric q;
  q.a00 = double(a[kA00]) + b[kA00]; q.a11 = double(a[kA11]) + b[kA11]; q.a22 = double(a[kA22]) + b[kA22];
  q.a01 = double(a[kA01]) + b[kA01]; q.a02 = double(a[kA02]) + b[kA02]; q.a12 = double(a[kA12]) + b[kA12];
  q.b0 = double(a[kB0]) + b[kB0]; q.b1 = double(a[kB1]) + b[kB1]; q.b2 = double(a[kB2]) + b[kB2];
  q.c = double(a[kC]) + b[kC]; q.w = double(a[kW]) + b[kW];
  return q;
}

}  // namespace internal
}  // namespace poselod
