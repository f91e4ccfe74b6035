// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "internal/quadric_kernels.h"
#include "poselod/offline/quadric.h"

using namespace poselod;

namespace {

Affine3 random_affine(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Affine3 m;
  for (auto& row : m.m)
    for (double& v : row) v = u(rng);
  return m;
}

Quadric random_quadric(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Quadric q;
  q.a00 = u(rng); q.a11 = u(rng); q.a22 = u(rng); q.a01 = u(rng); q.a02 = u(rng); q.a12 = u(rng);
  q.b0 = u(rng); q.b1 = u(rng); q.b2 = u(rng); q.c = u(rng); q.w = 1;
  return q;
}

}  // namespace

TEST_CASE("v^T (M^T Q M) v equals (Mv)^T Q (Mv) for random affine M and symmetric Q", "[build][quadric]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Affine3 m = random_affine(rng);
    const Quadric q = random_quadric(rng);
    const double v[3] = {u(rng), u(rng), u(rng)};
    double mv[3];
    m.apply(v, mv);
    const double expected = q.error(mv[0], mv[1], mv[2]);
    const double got = q.transformed(m).error(v[0], v[1], v[2]);
    CHECK(got == Approx(expected).epsilon(1e-9).margin(1e-9));
  }
}

TEST_CASE("The float pull-back kernel matches Quadric::transformed", "[build][quadric][kernel]") {
  std::mt19937 rng(11);
  constexpr size_t n = 64;
  float qbuf[kQuadricCoeffCount][n], mbuf[12][n];
  std::vector<Quadric> expected(n);
  for (size_t i = 0; i < n; ++i) {
    const Quadric q = random_quadric(rng);
    const Affine3 m = random_affine(rng);
    const double c[kQuadricCoeffCount] = {q.a00, q.a11, q.a22, q.a01, q.a02, q.a12, q.b0, q.b1, q.b2, q.c, q.w};
    for (unsigned k = 0; k < kQuadricCoeffCount; ++k) qbuf[k][i] = float(c[k]);
    for (int e = 0; e < 12; ++e) mbuf[e][i] = float(m.m[e / 4][e % 4]);
    Quadric qf = q;  // what the kernel sees after rounding to float
    qf.a00 = qbuf[kA00][i]; qf.a11 = qbuf[kA11][i]; qf.a22 = qbuf[kA22][i]; qf.a01 = qbuf[kA01][i];
    qf.a02 = qbuf[kA02][i]; qf.a12 = qbuf[kA12][i]; qf.b0 = qbuf[kB0][i]; qf.b1 = qbuf[kB1][i];
    qf.b2 = qbuf[kB2][i]; qf.c = qbuf[kC][i];
    Affine3 mf;
    for (int e = 0; e < 12; ++e) mf.m[e / 4][e % 4] = mbuf[e][i];
    expected[i] = qf.transformed(mf).scaled(0.5);
  }
  QuadricStreams out;
  out.resize(n);
  internal::QuadricPtrs ptrs;
  for (unsigned k = 0; k < kQuadricCoeffCount; ++k) ptrs.c[k] = out.coeff[k].data();
  const float* q[kQuadricCoeffCount];
  const float* m[12];
  for (unsigned k = 0; k < kQuadricCoeffCount; ++k) q[k] = qbuf[k];
  for (int e = 0; e < 12; ++e) m[e] = mbuf[e];
  internal::pullback_accumulate(n, q, m, 0.5f, ptrs, 0);
  for (size_t i = 0; i < n; ++i) {
    const Quadric got = out.load(i);
    CHECK(got.a00 == Approx(expected[i].a00).margin(1e-4));
    CHECK(got.a12 == Approx(expected[i].a12).margin(1e-4));
    CHECK(got.b1 == Approx(expected[i].b1).margin(1e-4));
    CHECK(got.c == Approx(expected[i].c).margin(1e-3));
    CHECK(got.w == Approx(0.5));
  }
}

TEST_CASE("Quadric::minimize finds the corner of three planes and refuses a single plane", "[build][quadric]") {
  const double p[3] = {0.3, -1.2, 2.5};
  Quadric q = Quadric::from_plane(1, 0, 0, -p[0], 1.0);
  double out[3];
  CHECK_FALSE(q.minimize(out));
  q += Quadric::from_plane(0, 1, 0, -p[1], 2.0);
  CHECK_FALSE(q.minimize(out));
  q += Quadric::from_plane(0, 0, 1, -p[2], 0.5);
  REQUIRE(q.minimize(out));
  for (int i = 0; i < 3; ++i) CHECK(out[i] == Approx(p[i]));
  CHECK(std::fabs(q.error(out[0], out[1], out[2])) < 1e-12);
  CHECK(q.error(p[0] + 1, p[1], p[2]) == Approx(1.0));  // unit distance from the weight-1 plane
}

TEST_CASE("A point quadric measures the squared distance to its point", "[build][quadric]") {
  const Quadric q = Quadric::from_point(1.0, -2.0, 0.5, 3.0);
  CHECK(q.error(1.0, -2.0, 0.5) == Approx(0.0).margin(1e-12));
  CHECK(q.error(2.0, -2.0, 0.5) == Approx(3.0));
  CHECK(q.error(1.0, 0.0, 1.5) == Approx(3.0 * 5.0));
  double out[3];
  REQUIRE(q.minimize(out));
  CHECK(out[1] == Approx(-2.0));
}
