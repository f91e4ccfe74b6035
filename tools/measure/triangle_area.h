// SPDX-License-Identifier: MIT
#pragma once

// The area of a triangle given by three xyz points (float or double), computed in double as half
// the length of the cross product of its edges from `a`. Degenerate triangles give 0; non-finite
// coordinates give a non-finite area (callers that sum areas check the total).

#include <cmath>

namespace poselod {

template <class T>
inline double triangle_area(const T* a, const T* b, const T* c) {
  const double e1[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
  const double e2[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
  const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

}  // namespace poselod
