// SPDX-License-Identifier: MIT
// Screen-space LOD selection over a level error table.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "poselod/playback/lod_select.h"

using namespace poselod;

namespace {

// A table like a bake's: errors falling roughly geometrically with detail, two flat stretches.
std::vector<LevelError> table() {
  std::vector<LevelError> t;
  const float errors[] = {0.2f, 0.09f, 0.05f, 0.05f, 0.02f, 0.011f, 0.004f, 0.004f, 0.001f, 0.0f};
  for (uint32_t i = 0; i < 10; ++i) t.push_back({i * 1000, 500 + i * 2000, errors[i]});
  return t;
}

}  // namespace

TEST_CASE("LOD selection: the allowed error projects to the pixel threshold", "[lod]") {
  const LodCamera camera{0.9f, 1440.0f};
  for (float d : {0.5f, 3.0f, 40.0f}) {
    const float e = allowed_error(d, camera, 2.0f);
    CHECK(e * camera.viewport_height / (2.0f * d * std::tan(0.5f * camera.vertical_fov)) == Approx(2.0f));
  }
  CHECK(allowed_error(0.0f, camera, 1.0f) > 0.0f);  // at the camera: tiny but positive
}

TEST_CASE("LOD selection: the chosen level is the coarsest within the allowed error", "[lod]") {
  const std::vector<LevelError> t = table();
  CHECK(error_for_splits(t, 0) == 0.2f);
  CHECK(error_for_splits(t, 9000) == 0.0f);
  CHECK(error_for_splits(t, 500) == Approx(0.145f));
  CHECK(splits_for_error(t, 1.0f) == 0);
  CHECK(splits_for_error(t, 0.0f) == 9000);
  std::mt19937 rng(3);
  for (int i = 0; i < 2000; ++i) {
    const float allowed = 0.21f * std::pow(float(rng() % 10000) / 10000.0f, 3.0f);
    const uint32_t s = splits_for_error(t, allowed);
    CAPTURE(allowed, s);
    CHECK(error_for_splits(t, s) <= allowed * (1 + 1e-5f) + 1e-7f);
    if (s > 0) CHECK(error_for_splits(t, s - 1) > allowed);
  }
}

TEST_CASE("LOD selection: levels get coarser as the distance grows, and hysteresis holds a level", "[lod]") {
  const std::vector<LevelError> t = table();
  const LodCamera camera;
  // Without memory of the last frame: monotone in distance.
  uint32_t previous = ~0u;
  for (float d = 0.05f; d < 400.0f; d *= 1.05f) {
    const uint32_t s = splits_for_error(t, allowed_error(d, camera, 1.0f));
    CHECK(s <= previous);
    previous = s;
  }
  CHECK(previous == 0);
  // Walking away and back with hysteresis: monotone each way, and coarsening waits for the margin.
  const float h = 0.2f;
  uint32_t current = 9000;
  std::vector<uint32_t> away;
  for (float d = 0.05f; d < 400.0f; d *= 1.05f) {
    const float allowed = allowed_error(d, camera, 1.0f);
    const uint32_t s = select_splits(t, allowed, current, h);
    CHECK(s <= current);
    CHECK(error_for_splits(t, s) <= allowed * (1 + 1e-5f));  // never over budget
    if (s < current) CHECK(error_for_splits(t, s) <= allowed * (1 - h) * (1 + 1e-5f) + 1e-7f);
    current = s;
    away.push_back(s);
  }
  for (float d = 400.0f; d > 0.05f; d /= 1.05f) {
    const uint32_t s = select_splits(t, allowed_error(d, camera, 1.0f), current, h);
    CHECK(s >= current);
    current = s;
  }
  // Jitter at a boundary: a distance wobbling by less than the hysteresis band settles on one
  // level within two frames and then stays there; without hysteresis it flips every frame.
  const float allowed = 0.03f;
  uint32_t held = select_splits(t, allowed, 9000, h), flips_with = 0, flips_without = 0;
  uint32_t plain = splits_for_error(t, allowed);
  for (int frame = 0; frame < 20; ++frame) {
    const float jitter = allowed * (frame % 2 ? 1.05f : 0.97f);
    const uint32_t s = select_splits(t, jitter, held, h);
    if (frame >= 2 && s != held) ++flips_with;
    held = s;
    const uint32_t p = splits_for_error(t, jitter);
    if (p != plain) ++flips_without;
    plain = p;
  }
  CHECK(flips_with == 0);
  CHECK(flips_without == 20);
}

TEST_CASE("LOD selection: the batch form equals the one-instance form", "[lod]") {
  const std::vector<LevelError> t = table();
  const LodCamera camera{1.2f, 900.0f};
  std::mt19937 rng(11);
  const size_t n = 5000;
  std::vector<float> distances(n);
  std::vector<uint32_t> current(n), out(n);
  for (size_t i = 0; i < n; ++i) {
    distances[i] = 0.1f + float(rng() % 100000) / 500.0f;
    current[i] = rng() % 9001;
  }
  REQUIRE(select_splits_batch(t, camera, 1.5f, 0.1f, distances, current, out) == Status::kOk);
  for (size_t i = 0; i < n; ++i)
    REQUIRE(out[i] == select_splits(t, allowed_error(distances[i], camera, 1.5f), current[i], 0.1f));
}

TEST_CASE("LOD selection: the batch form equals the one-instance form bit for bit over many distances", "[lod]") {
  // Log-uniform distances hit interpolated split counts at every rounding boundary; the batch must
  // compute the allowed error exactly as allowed_error does. Tables with flat stretches, one and
  // no entry, many entries close together (several to a bucket of the batch's lookup), errors
  // over too many octaves for that lookup (the binary search then), and a table of zeros.
  const std::vector<LevelError> full = table();
  const std::vector<LevelError> one{{7, 100, 0.1f}};
  const std::vector<LevelError> none;
  std::vector<LevelError> dense, wide, zeros;
  for (uint32_t i = 0; i < 3000; ++i) dense.push_back({i * 3, i * 6 + 10, 0.02f * (1.0f - float(i) / 2999.0f)});
  for (uint32_t i = 0; i < 40; ++i) wide.push_back({i * 100, i * 200 + 10, 
                      i == 39 ? 0.0f : float(1e30 * std::pow(1e-60, double(i) / 38.0))});
  for (uint32_t i = 0; i < 5; ++i) zeros.push_back({i, i + 1, 0.0f});
  const LodCamera camera{1.0f, 1080.0f};
  std::mt19937 rng(5);
  const size_t n = 200000;
  std::vector<float> distances(n);
  std::vector<uint32_t> current(n), out(n);
  for (size_t i = 0; i < n; ++i) {
    distances[i] = 0.05f * std::pow(10000.0f, float(rng() >> 8) / 16777216.0f);
    current[i] = rng() % 9001;
  }
  distances[0] = 0.0f;
  for (const std::vector<LevelError>* t : std::initializer_list<const std::vector<LevelError>*>{&full, &one, &none, &dense, &wide, &zeros}) {
    REQUIRE(valid_level_table(*t, 1u << 30, 1u << 30));
    for (float threshold : {1.0f, 0.7f, 0.0f, -0.0f, -1.0f}) {
      REQUIRE(select_splits_batch(*t, camera, threshold, 0.1f, distances, current, out) == Status::kOk);
      size_t differ = 0;
      for (size_t i = 0; i < n; ++i)
        differ += out[i] != select_splits(*t, allowed_error(distances[i], camera, threshold), current[i], 0.1f);
      CAPTURE(t->size(), threshold);
      CHECK(differ == 0);
    }
  }
}
