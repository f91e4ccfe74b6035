// SPDX-License-Identifier: MIT
#include "poselod/offline/quadric.h"

#include <cmath>

namespace poselod {

Quadric Quadric::from_plane(double nx, double ny, double nz, double d, double weight) {
  Quadric q;
  q.a00 = weight * nx * nx;
  q.a11 = weight * ny * ny;
  q.a22 = weight * nz * nz;
  q.a01 = weight * nx * ny;
  q.a02 = weight * nx * nz;
  q.a12 = weight * ny * nz;
  q.b0 = weight * nx * d;
  q.b1 = weight * ny * d;
  q.b2 = weight * nz * d;
  q.c = weight * d * d;
  q.w = weight;
  return q;
}

Quadric Quadric::from_point(double px, double py, double pz, double weight) {
  Quadric q;
  q.a00 = q.a11 = q.a22 = weight;
  q.b0 = -weight * px;
  q.b1 = -weight * py;
  q.b2 = -weight * pz;
  q.c = weight * (px * px + py * py + pz * pz);
  q.w = weight;
  return q;
}

Quadric& Quadric::operator+=(const Quadric& o) {
  a00 += o.a00; a11 += o.a11; a22 += o.a22; a01 += o.a01; a02 += o.a02; a12 += o.a12;
  b0 += o.b0; b1 += o.b1; b2 += o.b2; c += o.c; w += o.w;
  return *this;
}

Quadric Quadric::scaled(double s) const {
  Quadric q = *this;
  q.a00 *= s; q.a11 *= s; q.a22 *= s; q.a01 *= s; q.a02 *= s; q.a12 *= s;
  q.b0 *= s; q.b1 *= s; q.b2 *= s; q.c *= s; q.w *= s;
  return q;
}

double Quadric::error(double x, double y, double z) const {
  const double ax = a00 * x + a01 * y + a02 * z;
  const double ay = a01 * x + a11 * y + a12 * z;
  const double az = a02 * x + a12 * y + a22 * z;
  return x * ax + y * ay + z * az + 2.0 * (b0 * x + b1 * y + b2 * z) + c;
}

Quadric Quadric::transformed(const Affine3& m) const {
  const double A[3][3] = {{a00, a01, a02}, {a01, a11, a12}, {a02, a12, a22}};
  const double b[3] = {b0, b1, b2};
  double R[3][3], t[3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R[i][j] = m.m[i][j];
    t[i] = m.m[i][3];
  }
  double AR[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) AR[i][j] = A[i][0] * R[0][j] + A[i][1] * R[1][j] + A[i][2] * R[2][j];
  double Ra[3][3];  // R^T A R
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Ra[i][j] = R[0][i] * AR[0][j] + R[1][i] * AR[1][j] + R[2][i] * AR[2][j];
  double At_b[3];
  for (int i = 0; i < 3; ++i) At_b[i] = A[i][0] * t[0] + A[i][1] * t[1] + A[i][2] * t[2] + b[i];
  Quadric q;
  q.a00 = Ra[0][0]; q.a11 = Ra[1][1]; q.a22 = Ra[2][2];
  q.a01 = Ra[0][1]; q.a02 = Ra[0][2]; q.a12 = Ra[1][2];
  q.b0 = R[0][0] * At_b[0] + R[1][0] * At_b[1] + R[2][0] * At_b[2];
  q.b1 = R[0][1] * At_b[0] + R[1][1] * At_b[1] + R[2][1] * At_b[2];
  q.b2 = R[0][2] * At_b[0] + R[1][2] * At_b[1] + R[2][2] * At_b[2];
  const double tAt = t[0] * (At_b[0] - b[0]) + t[1] * (At_b[1] - b[1]) + t[2] * (At_b[2] - b[2]);
  q.c = tAt + 2.0 * (b[0] * t[0] + b[1] * t[1] + b[2] * t[2]) + c;
  q.w = w;
  return q;
}

bool Quadric::minimize(double out[3], double relative_epsilon) const {
  // Gaussian elimination with partial pivoting on the symmetric 3x3 system A x = -b.
  double M[3][4] = {{a00, a01, a02, -b0}, {a01, a11, a12, -b1}, {a02, a12, a22, -b2}};
  const double scale = std::fmax(std::fabs(a00), std::fmax(std::fabs(a11), std::fabs(a22)));
  if (!(scale > 0) || !std::isfinite(scale)) return false;
  for (int col = 0; col < 3; ++col) {
    int pivot = col;
    for (int r = col + 1; r < 3; ++r)
      if (std::fabs(M[r][col]) > std::fabs(M[pivot][col])) pivot = r;
    if (std::fabs(M[pivot][col]) <= relative_epsilon * scale) return false;
    if (pivot != col)
      for (int k = 0; k < 4; ++k) std::swap(M[col][k], M[pivot][k]);
    for (int r = col + 1; r < 3; ++r) {
      const double f = M[r][col] / M[col][col];
      for (int k = col; k < 4; ++k) M[r][k] -= f * M[col][k];
    }
  }
  for (int r = 2; r >= 0; --r) {
    double s = M[r][3];
    for (int k = r + 1; k < 3; ++k) s -= M[r][k] * out[k];
    out[r] = s / M[r][r];
  }
  return std::isfinite(out[0]) && std::isfinite(out[1]) && std::isfinite(out[2]);
}

void QuadricStreams::resize(size_t count) {
  for (auto& c : coeff) c.assign(count, 0.0f);
}

Quadric QuadricStreams::load(size_t i) const {
  Quadric q;
  q.a00 = coeff[kA00][i]; q.a11 = coeff[kA11][i]; q.a22 = coeff[kA22][i];
  q.a01 = coeff[kA01][i]; q.a02 = coeff[kA02][i]; q.a12 = coeff[kA12][i];
  q.b0 = coeff[kB0][i]; q.b1 = coeff[kB1][i]; q.b2 = coeff[kB2][i];
  q.c = coeff[kC][i]; q.w = coeff[kW][i];
  return q;
}

void QuadricStreams::store(size_t i, const Quadric& q) {
  coeff[kA00][i] = float(q.a00); coeff[kA11][i] = float(q.a11); coeff[kA22][i] = float(q.a22);
  coeff[kA01][i] = float(q.a01); coeff[kA02][i] = float(q.a02); coeff[kA12][i] = float(q.a12);
  coeff[kB0][i] = float(q.b0); coeff[kB1][i] = float(q.b1); coeff[kB2][i] = float(q.b2);
  coeff[kC][i] = float(q.c); coeff[kW][i] = float(q.w);
}

}  // namespace poselod
