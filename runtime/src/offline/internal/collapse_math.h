// SPDX-License-Identifier: MIT
#pragma once

// Small double-precision helpers of the collapse engine's files (points as double[3] or Vec3).

#include <cmath>

#include "internal/vec3.h"
#include "poselod/offline/quadric.h"

namespace poselod {
namespace internal {

inline double distance(const double a[3], const double b[3]) { return glm::distance(load3(a), load3(b)); }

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
