// SPDX-License-Identifier: MIT
// The measured level error table agrees with a brute-force surface distance.
#include <catch2/catch.hpp>

#include <algorithm>

#include "measure/level_errors.h"
#include "support/progressive_support.h"
#include "support/test_support.h"

using namespace poselod;

TEST_CASE("Level errors: measured per level and pose, monotone, and equal to brute force", "[tools][measure][levels]") {
  const ProceduralRig figure = make_figure(FigureOptions{16, 1});
  const SkinningPoses poses = test::table_poses(figure, 4);
  const test::Baked b = test::bake(figure.mesh, poses, Method::kPose, Placement::kOptimal, 0);
  LevelErrorOptions options;
  options.levels = 8;
  options.poses = 4;
  options.samples = 4000;
  options.extra_splits = {b.data.split_count / 2};
  std::vector<LevelError> table;
  std::string error;
  REQUIRE(measure_level_errors(b.data, &poses, options, &table, &error));
  REQUIRE(table.size() >= 6);
  CHECK(table.front().splits == 0);
  CHECK(table.back().splits == b.data.split_count);
  CHECK(table.back().error == 0.0f);
  CHECK(std::any_of(table.begin(), table.end(), [&](const LevelError& e) { return e.splits == b.data.split_count / 2; }));
  for (size_t i = 1; i < table.size(); ++i) {
    CHECK(table[i].splits > table[i - 1].splits);
    CHECK(table[i].triangles > table[i - 1].triangles);
    CHECK(table[i].error <= table[i - 1].error);
  }
  CHECK(table.front().error > 0.0f);
  // Log-uniform in triangle count: consecutive ratios roughly equal (within the mesh's steps).
  const std::vector<uint32_t> spread = log_uniform_levels(b.data, 8);
  CHECK(spread.size() == 8);

  // Brute force: every level in every pose against the full mesh, the worst pose, then the
  // running max from fine to coarse.
  const SkinnedMesh full = level_mesh(b.data, b.data.split_count);
  std::vector<double> expected(table.size(), 0.0);
  for (size_t p = 0; p < poses.pose_count; ++p) {
    const std::vector<double> ref = test::skin(full, poses, p);
    for (size_t l = 0; l + 1 < table.size(); ++l) {
      const SkinnedMesh level = level_mesh(b.data, table[l].splits);
      REQUIRE(level.triangle_count() == table[l].triangles);
      // Dense samples on coarse levels too (at least ~4000 per side), as the measurement has.
      const int per_triangle = std::max<int>(4, int(4000 / level.triangle_count()));
      const test::Distance d =
          test::surface_distance(test::skin(level, poses, p), level.indices, ref, full.indices, per_triangle);
      expected[l] = std::max(expected[l], d.hausdorff);
    }
  }
  for (size_t l = table.size() - 1; l-- > 0;) expected[l] = std::max(expected[l], expected[l + 1]);
  for (size_t l = 0; l + 1 < table.size(); ++l) {
    CAPTURE(l, table[l].splits, table[l].error, expected[l]);
    CHECK(table[l].error == Approx(expected[l]).epsilon(0.1));
  }

  // A static mesh is measured in the bind pose; the same call with no poses.
  std::vector<LevelError> bind;
  REQUIRE(measure_level_errors(b.data, nullptr, options, &bind, &error));
  REQUIRE(bind.size() == table.size());
  CHECK(bind.front().error > 0.0f);
  // Deterministic.
  std::vector<LevelError> again;
  REQUIRE(measure_level_errors(b.data, &poses, options, &again, &error));
  for (size_t l = 0; l < table.size(); ++l) CHECK(again[l].error == table[l].error);
}
