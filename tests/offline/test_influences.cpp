// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <random>

#include "poselod/offline/influences.h"

using namespace poselod;

TEST_CASE("blend_influences interpolates, merges joints, caps and renormalizes", "[build][influences]") {
  InfluenceSet a;
  a.count = 2;
  a.joint[0] = 3, a.weight[0] = 0.75f;
  a.joint[1] = 5, a.weight[1] = 0.25f;
  InfluenceSet b;
  b.count = 2;
  b.joint[0] = 5, b.weight[0] = 0.5f;
  b.joint[1] = 9, b.weight[1] = 0.5f;
  const InfluenceSet m = blend_influences(a, b, 0.5, 4);
  REQUIRE(m.count == 3);
  CHECK(m.joint[0] == 3);  // 0.375, tied with joint 5 (0.125 + 0.25): the lower index first
  CHECK(m.weight[0] == Approx(0.375));
  CHECK(m.joint[1] == 5);
  CHECK(m.weight[1] == Approx(0.375));
  CHECK(m.joint[2] == 9);
  CHECK(m.weight[2] == Approx(0.25));
  const InfluenceSet capped = blend_influences(a, b, 0.5, 2);
  REQUIRE(capped.count == 2);
  CHECK(capped.weight[0] + capped.weight[1] == Approx(1.0));
  CHECK(capped.weight[0] == Approx(0.5));
  // t = 0 and t = 1 reproduce the endpoints.
  const InfluenceSet at0 = blend_influences(a, b, 0.0, 4);
  CHECK(at0.count == 2);
  CHECK(at0.joint[0] == 3);
  CHECK(at0.weight[0] == Approx(0.75));
}

TEST_CASE("quantize_weights sums exactly to the format's maximum", "[build][influences]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (uint32_t max_value : {255u, 65535u}) {
    for (int trial = 0; trial < 500; ++trial) {
      float w[8];
      const uint32_t n = trial % 2 ? 4 : 8;
      float sum = 0;
      for (uint32_t i = 0; i < n; ++i) sum += w[i] = (i == 0 || u(rng) > 0.4f) ? u(rng) : 0.0f;
      if (sum == 0) w[0] = 1;
      uint32_t q[8];
      quantize_weights(w, n, max_value, q);
      uint32_t total = 0;
      for (uint32_t i = 0; i < n; ++i) {
        total += q[i];
        if (w[i] == 0) CHECK(q[i] == 0);
        // Each value is within one unit of the exact share.
        CHECK(std::fabs(double(q[i]) - double(w[i]) / sum * max_value) <= 1.0 + 1e-6);
      }
      CHECK(total == max_value);
    }
  }
}
