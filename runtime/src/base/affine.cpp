// SPDX-License-Identifier: MIT
#include "poselod/base/affine.h"

namespace poselod {

Affine3 inverse(const Affine3& a, bool* ok) {
  const double det = a.determinant3();
  Affine3 r;
  if (!(std::fabs(det) > 1e-300) || !std::isfinite(det)) {
    if (ok) *ok = false;
    return r;
  }
  if (ok) *ok = true;
  const double inv = 1.0 / det;
  const auto& m = a.m;
  r.m[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) * inv;
  r.m[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * inv;
  r.m[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * inv;
  r.m[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) * inv;
  r.m[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * inv;
  r.m[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * inv;
  r.m[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) * inv;
  r.m[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * inv;
  r.m[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * inv;
  for (int i = 0; i < 3; ++i)
    r.m[i][3] = -(r.m[i][0] * m[0][3] + r.m[i][1] * m[1][3] + r.m[i][2] * m[2][3]);
  return r;
}

Affine3 affine_from_trs(const double t[3], const double q[4], const double s[3]) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double n = x * x + y * y + z * z + w * w;
  const double k = n > 0 ? 2.0 / n : 0.0;
  const double xx = x * x * k, yy = y * y * k, zz = z * z * k;
  const double xy = x * y * k, xz = x * z * k, yz = y * z * k;
  const double wx = w * x * k, wy = w * y * k, wz = w * z * k;
  const double rot[3][3] = {{1 - yy - zz, xy - wz, xz + wy},
                            {xy + wz, 1 - xx - zz, yz - wx},
                            {xz - wy, yz + wx, 1 - xx - yy}};
  Affine3 a;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a.m[r][c] = rot[r][c] * s[c];
    a.m[r][3] = t[r];
  }
  return a;
}

Affine3 affine_rotation(const double axis[3], double angle) {
  const double h = 0.5 * angle, sh = std::sin(h);
  const double q[4] = {axis[0] * sh, axis[1] * sh, axis[2] * sh, std::cos(h)};
  const double t[3] = {0, 0, 0}, s[3] = {1, 1, 1};
  return affine_from_trs(t, q, s);
}

}  // namespace poselod
