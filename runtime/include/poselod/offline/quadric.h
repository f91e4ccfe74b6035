// SPDX-License-Identifier: MIT
#pragma once

// Quadric error: a symmetric 4x4 Q = [A b; b^T c] with error(x) = x^T A x + 2 b.x + c for the
// homogeneous point [x; 1], plus the accumulated weight w (sum of plane areas). The error per
// unit weight, error(x) / w, is a mean squared distance in the quadric's units.
//
// Quadric (doubles) is the value type for solves and tests; QuadricStreams stores many as 11
// float SoA streams, one per coefficient (the 10 unique coefficients of Q, then w).

#include <cstddef>
#include <vector>

#include "poselod/base/affine.h"

namespace poselod {

enum QuadricCoeff : unsigned { kA00, kA11, kA22, kA01, kA02, kA12, kB0, kB1, kB2, kC, kW, kQuadricCoeffCount };

struct Quadric {
  double a00 = 0, a11 = 0, a22 = 0, a01 = 0, a02 = 0, a12 = 0, b0 = 0, b1 = 0, b2 = 0, c = 0, w = 0;

  // weight * p p^T for the plane p = [n; d] (n unit, d = -n.a for a point a on the plane).
  static Quadric from_plane(double nx, double ny, double nz, double d, double weight);
  // weight * |x - p|^2: the squared distance to a point.
  static Quadric from_point(double px, double py, double pz, double weight);

  Quadric& operator+=(const Quadric& o);
  Quadric scaled(double s) const;
  double error(double x, double y, double z) const;  // x^T A x + 2 b.x + c (not divided by w)

  // M^T Q M for the affine M = [R t; 0 1]: the error of x under the result equals the error of
  // M x under this quadric. The weight is kept.
  Quadric transformed(const Affine3& m) const;

  // Minimizer of error(): solves A x = -b. Returns false when A is ill-conditioned (the smallest
  // pivot relative to the largest diagonal entry is below `relative_epsilon`).
  bool minimize(double out[3], double relative_epsilon = 1e-9) const;
};

struct QuadricStreams {
  std::vector<float> coeff[kQuadricCoeffCount];  // each holds `count` floats (callers pad)

  void resize(size_t count);
  size_t size() const { return coeff[0].size(); }
  Quadric load(size_t i) const;
  void store(size_t i, const Quadric& q);
};

}  // namespace poselod
