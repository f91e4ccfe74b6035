// SPDX-License-Identifier: MIT
// LOD selection used wrongly: the batch with mismatched or missing arrays, the one-instance
// functions with null, empty and invalid level tables and odd distances and errors. Every call
// either works within the table's bounds or fails with a Status and writes nothing.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "misuse_support.h"
#include "poselod/playback/lod_select.h"

using namespace poselod;
using namespace poselod::misuse_test;

TEST_CASE("LOD misuse: the batch refuses mismatched or missing arrays and writes nothing", "[lod][misuse]") {
  const std::vector<LevelError> table = {{0, 100, 1.0f}, {50, 300, 0.2f}, {100, 500, 0.0f}};
  const LodCamera camera;
  const size_t n = 100;  // enough for the batch's bucket lookup
  std::vector<float> distances(n);
  std::vector<uint32_t> current(n, 0);
  for (size_t i = 0; i < n; ++i) distances[i] = 0.1f * float(i + 1);
  auto refused = [&](span<const LevelError> levels, span<const float> d, span<const uint32_t> c, size_t out_size) {
    std::vector<uint32_t> out(out_size, kSentinel);
    const Status s = select_splits_batch(levels, camera, 1.0f, 0.1f, d, c, out);
    return names(s, "invalid") && all_equal(out, kSentinel);
  };
  CHECK(refused(table, distances, current, n + 1));  // out longer
  CHECK(refused(table, distances, current, n - 1));  // out shorter
  CHECK(refused(table, distances, span<const uint32_t>(current.data(), n - 1), n));
  CHECK(refused(table, span<const float>(distances.data(), n - 1), current, n));
  CHECK(refused(table, distances, {}, n));
  CHECK(refused(table, {}, current, n));
  CHECK(refused(table, span<const float>(nullptr, n), current, n));
  CHECK(refused(table, distances, span<const uint32_t>(nullptr, n), n));
  CHECK(refused(span<const LevelError>(nullptr, 3), distances, current, n));
  CHECK(refused({}, distances, current, n + 1));  // checked whatever the table
  CHECK(select_splits_batch(table, camera, 1.0f, 0.1f, distances, current, span<uint32_t>(nullptr, n)) ==
        Status::kInvalidArgument);
  // An empty batch is fine, with or without data.
  CHECK(select_splits_batch(table, camera, 1.0f, 0.1f, {}, {}, {}) == Status::kOk);
  CHECK(select_splits_batch(span<const LevelError>(nullptr, 3), camera, 1.0f, 0.1f, {}, {}, {}) == Status::kOk);
  // Matching arrays: every entry written, as select_splits gives; in place too.
  std::vector<uint32_t> out(n, kSentinel);
  REQUIRE(select_splits_batch(table, camera, 1.0f, 0.1f, distances, current, out) == Status::kOk);
  for (size_t i = 0; i < n; ++i)
    REQUIRE(out[i] == select_splits(table, allowed_error(distances[i], camera, 1.0f), current[i], 0.1f));
  std::vector<uint32_t> in_place = out;
  REQUIRE(select_splits_batch(table, camera, 1.0f, 0.1f, distances, in_place, in_place) == Status::kOk);
  for (size_t i = 0; i < n; ++i)
    REQUIRE(in_place[i] == select_splits(table, allowed_error(distances[i], camera, 1.0f), out[i], 0.1f));
  // Tables of fewer than two entries: every entry written.
  std::vector<uint32_t> one(n, kSentinel);
  REQUIRE(select_splits_batch(std::vector<LevelError>{{7, 10, 0.5f}}, camera, 1.0f, 0.1f, distances, current, one) ==
          Status::kOk);
  CHECK(all_equal(one, 7u));
  REQUIRE(select_splits_batch({}, camera, 1.0f, 0.1f, distances, current, one) == Status::kOk);
  CHECK(all_equal(one, 0u));
}

TEST_CASE("LOD misuse: the one-instance functions take null, empty and invalid tables and odd inputs",
          "[lod][misuse]") {
  const span<const LevelError> null_table(nullptr, 5);
  CHECK(!valid_level_table(null_table, 100, 100));
  CHECK(valid_level_table({}, 0, 0));
  CHECK(error_for_splits(null_table, 3) == 0.0f);
  CHECK(splits_for_error(null_table, 0.1f) == 0);
  CHECK(select_splits(null_table, 0.1f, 3) == 0);
  CHECK(error_for_splits({}, 3) == 0.0f);
  CHECK(splits_for_error({}, 0.1f) == 0);
  CHECK(select_splits({}, 0.1f, 3) == 0);

  const std::vector<LevelError> table = {{0, 100, 1.0f}, {50, 300, 0.2f}, {100, 500, 0.0f}};
  CHECK(select_splits(table, INFINITY, 100) == 0);
  CHECK(select_splits(table, -1.0f, 0) == 100);
  CHECK(select_splits(table, NAN, 40) <= 100);
  CHECK(select_splits(table, 0.5f, 0xFFFFFFFFu) <= 100);
  CHECK(error_for_splits(table, 0xFFFFFFFFu) == 0.0f);
  CHECK(std::isinf(coverage_for_error(1.0, 0.0, 1080.0f, 1.0f)));
  CHECK(std::isinf(coverage_for_error(1.0, 0.01, 0.0f, 1.0f)));
  CHECK(coverage_for_error(1.0, 0.01, 1000.0f, 1.0f) == Approx(0.2));
  CHECK(allowed_error(NAN, LodCamera(), 1.0f) == allowed_error(0.0f, LodCamera(), 1.0f));

  // Tables that do not validate (splits out of order, errors growing, NaN, infinite, negative):
  // the answers are not meaningful, but stay within the table's split counts, in the batch too.
  // The sanitizers check that nothing is read out of bounds and no float converts to an integer
  // out of range. First errors growing by one bucket of the batch's lookup (the first entry's
  // error below the smallest), then random tables.
  const LodCamera camera;
  const std::vector<LevelError> growing = {{0, 10, 0.5f}, {10, 20, 0.54f}, {20, 30, 0.0f}};
  std::vector<float> distances(100);
  std::vector<uint32_t> current(100, 5), out(100);
  for (size_t i = 0; i < distances.size(); ++i) distances[i] = 0.01f * float(i * i);
  REQUIRE(select_splits_batch(growing, camera, 1.0f, 0.1f, distances, current, out) == Status::kOk);
  for (size_t i = 0; i < out.size(); ++i) REQUIRE(out[i] <= 20);
  std::mt19937 rng(17);
  const float odd[] = {NAN, INFINITY, -INFINITY, -1.0f, 0.0f, 1e-30f, 1e30f, 0.5f};
  for (size_t i = 0; i < distances.size(); ++i) distances[i] = i % 7 == 0 ? odd[i % 8] : float(rng() % 1000) / 10.0f;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<LevelError> bad(2 + rng() % 12);
    uint32_t largest = 0;
    for (LevelError& e : bad) {
      e.splits = rng() % 3 == 0 ? 0xFFFFFFF0u + rng() % 16 : rng() % 1000;
      e.error = rng() % 4 == 0 ? odd[rng() % 8] : float(rng() % 1000) / 100.0f;
      largest = std::max(largest, e.splits);
    }
    for (uint32_t& c : current) c = rng() % 2000;
    CAPTURE(trial);
    for (float allowed : odd) {
      REQUIRE(splits_for_error(bad, allowed) <= largest);
      REQUIRE(select_splits(bad, allowed, rng() % 2000, 0.1f) <= largest);
      (void)error_for_splits(bad, rng() % 2000);
    }
    REQUIRE(select_splits_batch(bad, camera, 1.0f, 0.1f, distances, current, out) == Status::kOk);
    for (size_t i = 0; i < out.size(); ++i) REQUIRE(out[i] <= largest);
  }
}
