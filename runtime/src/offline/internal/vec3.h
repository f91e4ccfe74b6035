// SPDX-License-Identifier: MIT
#pragma once

// The offline layer's small-vector math: GLM's dvec3, with loads and stores for the double[3]
// fields of the public structs (which stay plain arrays so that the headers need no GLM).

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "poselod/base/affine.h"

namespace poselod {
namespace internal {

using Vec3 = glm::dvec3;

inline Vec3 load3(const double v[3]) { return Vec3(v[0], v[1], v[2]); }
inline void store3(const Vec3& v, double out[3]) {
  out[0] = v.x;
  out[1] = v.y;
  out[2] = v.z;
}

// v / |v|; a zero vector stays zero (glm::normalize would divide by zero).
inline Vec3 normalized_or_zero(const Vec3& v) {
  const double n = glm::length(v);
  return n > 0 ? v / n : v;
}

// The translation column of an affine map, and its linear part applied to a direction.
inline Vec3 translation_of(const Affine3& a) { return Vec3(a.m[0][3], a.m[1][3], a.m[2][3]); }
inline Vec3 linear_of(const Affine3& a, const Vec3& v) {
  return Vec3(a.m[0][0] * v.x + a.m[0][1] * v.y + a.m[0][2] * v.z, a.m[1][0] * v.x + a.m[1][1] * v.y + a.m[1][2] * v.z,
              a.m[2][0] * v.x + a.m[2][1] * v.y + a.m[2][2] * v.z);
}

// Unnormalized normal of triangle a, b, c (counter-clockwise front).
inline Vec3 triangle_normal(const Vec3& a, const Vec3& b, const Vec3& c) { return glm::cross(b - a, c - a); }

}  // namespace internal
}  // namespace poselod
