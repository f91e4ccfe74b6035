// SPDX-License-Identifier: MIT
#pragma once

// Affine3: a 3x4 row-major affine transform [A | t] acting on column vectors, as plain doubles.
// Used for skeleton maths (a few hundred joints); the per-vertex loops use float streams instead.

#include <cmath>

namespace poselod {

struct Affine3 {
  double m[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};

  static Affine3 identity() { return Affine3{}; }
  // From a column-major 4x4 (glTF / GLM layout): element (row r, col c) is m16[c*4 + r].
  template <class T>
  static Affine3 from_column_major(const T* m16) {
    Affine3 a;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) a.m[r][c] = double(m16[c * 4 + r]);
    return a;
  }
  template <class T>
  void to_column_major(T* m16) const {
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 3; ++r) m16[c * 4 + r] = T(m[r][c]);
      m16[c * 4 + 3] = T(c == 3 ? 1 : 0);
    }
  }
  void apply(const double p[3], double out[3]) const {
    for (int r = 0; r < 3; ++r) out[r] = m[r][0] * p[0] + m[r][1] * p[1] + m[r][2] * p[2] + m[r][3];
  }
  void apply_linear(const double p[3], double out[3]) const {
    for (int r = 0; r < 3; ++r) out[r] = m[r][0] * p[0] + m[r][1] * p[1] + m[r][2] * p[2];
  }
  double determinant3() const {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  }
  bool is_finite() const {
    for (const auto& row : m)
      for (double v : row)
        if (!std::isfinite(v)) return false;
    return true;
  }
};

inline Affine3 operator*(const Affine3& a, const Affine3& b) {
  Affine3 r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      double s = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
      if (j == 3) s += a.m[i][3];
      r.m[i][j] = s;
    }
  }
  return r;
}

// Inverse of an affine transform; `ok` false when the linear part is singular (|det| < 1e-300).
Affine3 inverse(const Affine3& a, bool* ok = nullptr);

// Unit quaternion (x, y, z, w) to a rotation matrix; translation and scale compose as T * R * S.
Affine3 affine_from_trs(const double t[3], const double q[4], const double s[3]);

// Rotation by `angle` radians about the unit `axis`.
Affine3 affine_rotation(const double axis[3], double angle);

}  // namespace poselod
