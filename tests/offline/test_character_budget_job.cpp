// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

#include "poselod/offline/character_budget_job.h"
#include "procedural/procedural_rig.h"
#include "support/progressive_support.h"

using namespace poselod;

namespace {

// Two figures of different resolution, each simplified to its base with the whole sequence kept.
struct TwoMeshes {
  test::Baked coarse, fine;
};

const TwoMeshes& two_meshes() {
  static const TwoMeshes m = [] {
    TwoMeshes t;
    FigureOptions a, b;
    a.resolution = 24;
    b.resolution = 32;
    const ProceduralRig ra = make_figure(a), rb = make_figure(b);
    t.coarse = test::bake(ra.mesh, test::table_poses(ra, 4), Method::kPose, Placement::kOptimal, 0);
    t.fine = test::bake(rb.mesh, test::table_poses(rb, 4), Method::kPose, Placement::kOptimal, 0);
    return t;
  }();
  return m;
}

CharacterBudget run(const std::vector<BudgetMesh>& meshes, size_t target, double max_error) {
  CharacterBudgetJob job;
  job.meshes = meshes;
  job.target_triangle_count = target;
  job.max_error = max_error;
  CharacterBudget out;
  job.out = &out;
  std::string message;
  REQUIRE(job.run(&message) == Status::kOk);
  return out;
}

double level_error(const BudgetMesh& m, uint32_t s) { return double(m.levels.error_at(s)) * m.error_scale; }

// The reference: every split of every mesh in one list, sorted as the job promises (level error
// descending, then mesh, then split), applied from the bases while the target allows.
std::vector<uint32_t> brute_force(const std::vector<BudgetMesh>& meshes, size_t target) {
  std::vector<std::tuple<double, uint32_t, uint32_t>> all;
  for (uint32_t i = 0; i < meshes.size(); ++i)
    for (uint32_t s = 0; s < meshes[i].levels.split_count; ++s) all.emplace_back(-level_error(meshes[i], s), i, s);
  std::sort(all.begin(), all.end());
  std::vector<uint32_t> splits(meshes.size(), 0);
  size_t total = 0;
  for (const BudgetMesh& m : meshes) total += m.levels.triangles_at(0);
  for (const auto& [neg_error, mesh, split] : all) {
    REQUIRE(split == splits[mesh]);  // each mesh's own order is kept
    const ProgressiveMeshView& v = meshes[mesh].levels;
    const size_t added = v.triangles_at(split + 1) - v.triangles_at(split);
    if (total + added > target) break;
    total += added;
    ++splits[mesh];
  }
  return splits;
}

}  // namespace

TEST_CASE("character budget: one order over all meshes, as a sorted list of every split gives", "[offline][budget]") {
  const TwoMeshes& m = two_meshes();
  const std::vector<BudgetMesh> meshes = {{m.coarse.data.view(), 1.0}, {m.fine.data.view(), 1.0}};
  const size_t full = m.coarse.data.view().triangle_count() + m.fine.data.view().triangle_count();
  REQUIRE(m.coarse.data.split_count > 100);
  REQUIRE(m.fine.data.split_count > 100);
  for (double ratio : {0.03, 0.1, 0.25, 0.5}) {
    const size_t target = size_t(ratio * double(full));
    const CharacterBudget b = run(meshes, target, std::numeric_limits<double>::infinity());
    CHECK(b.split_counts == brute_force(meshes, target));
    CHECK(b.reached_target);
    CHECK(b.triangle_count <= target);
    CHECK(b.triangle_count + 4 >= target);  // a split adds at most a few triangles
    size_t sum = 0;
    for (size_t i = 0; i < meshes.size(); ++i) sum += meshes[i].levels.triangles_at(b.split_counts[i]);
    CHECK(sum == b.triangle_count);
    // Every split applied refined a level at least as bad as any level left.
    double lowest_applied = std::numeric_limits<double>::infinity(), highest_left = 0;
    for (size_t i = 0; i < meshes.size(); ++i) {
      if (b.split_counts[i] > 0) lowest_applied = std::min(lowest_applied, level_error(meshes[i], b.split_counts[i] - 1));
      highest_left = std::max(highest_left, b.errors[i]);
      CHECK(b.errors[i] == level_error(meshes[i], b.split_counts[i]));
    }
    CHECK(lowest_applied >= highest_left);
  }
}

TEST_CASE("character budget: a mesh whose errors count more keeps more of its triangles", "[offline][budget]") {
  const TwoMeshes& m = two_meshes();
  const ProgressiveMeshView v = m.coarse.data.view();
  const size_t target = v.triangle_count();  // half of the two copies together
  const CharacterBudget same = run({{v, 1.0}, {v, 1.0}}, target, std::numeric_limits<double>::infinity());
  CHECK(std::abs(int64_t(same.split_counts[0]) - int64_t(same.split_counts[1])) <= 1);
  const CharacterBudget scaled = run({{v, 1.0}, {v, 10.0}}, target, std::numeric_limits<double>::infinity());
  CHECK(scaled.split_counts[1] > scaled.split_counts[0]);
  CHECK(v.triangles_at(scaled.split_counts[1]) > v.triangles_at(scaled.split_counts[0]));
}

TEST_CASE("character budget: the error limit holds for every mesh, and alone keeps the coarsest such levels",
          "[offline][budget]") {
  const TwoMeshes& m = two_meshes();
  const std::vector<BudgetMesh> meshes = {{m.coarse.data.view(), 1.0}, {m.fine.data.view(), 2.0}};
  const double limit = 0.25 * level_error(meshes[0], m.coarse.data.split_count / 2);
  REQUIRE(limit > 0);
  const CharacterBudget alone = run(meshes, 0, limit);
  CHECK(alone.reached_target);
  for (size_t i = 0; i < meshes.size(); ++i) {
    CHECK(alone.errors[i] <= limit);
    if (alone.split_counts[i] > 0) CHECK(level_error(meshes[i], alone.split_counts[i] - 1) > limit);
  }
  // With a target too small for the limit, the limit wins and the result says so.
  const CharacterBudget both = run(meshes, 10, limit);
  CHECK(both.split_counts == alone.split_counts);
  CHECK_FALSE(both.reached_target);
  CHECK(both.triangle_count > 10);
  // No limit at all: the bases.
  const CharacterBudget bases = run(meshes, 0, std::numeric_limits<double>::infinity());
  CHECK(bases.split_counts == std::vector<uint32_t>{0, 0});
}

TEST_CASE("character budget: a removable mesh stays out only while its removal costs less than the end error",
          "[offline][budget]") {
  const TwoMeshes& m = two_meshes();
  const ProgressiveMeshView a = m.coarse.data.view(), b = m.fine.data.view();
  const double inf = std::numeric_limits<double>::infinity();
  const size_t full = a.triangle_count() + b.triangle_count();
  size_t removed = 0, back = 0;
  for (double ratio : {0.01, 0.05, 0.2}) {
    const size_t target = size_t(ratio * double(full));
    const CharacterBudget kept = run({{a, 1.0}, {b, 1.0}}, target, inf);
    // Removing mesh 0 costs what mesh 1 reaches at that target, give or take: below it, it goes.
    for (const double factor : {0.5, 2.0}) {
      CAPTURE(ratio, factor);
      const double removal = factor * kept.errors[1];
      BudgetMesh removable{a, 1.0};
      removable.removal_error = removal;
      const CharacterBudget r = run({removable, {b, 1.0}}, target, inf);
      CHECK(r.triangle_count <= target);
      (r.removed[0] ? removed : back) += 1;
      if (r.removed[0]) {
        CHECK(r.split_counts[0] == 0);
        CHECK(r.errors[0] == removal);
        // Left out: its removal costs less than every split that was applied.
        if (r.split_counts[1] > 0) CHECK(removal <= level_error({b, 1.0}, r.split_counts[1] - 1));
        CHECK(r.triangle_count == b.triangles_at(r.split_counts[1]));
        CHECK(r.split_counts[1] >= kept.split_counts[1]);  // its triangles went to mesh 1
      } else {
        CHECK(removal >= r.errors[1]);  // back: it cost more than where the job ended
      }
    }
    // Cheaper than anything: always out; dearer than the error limit: never.
    BudgetMesh cheap{a, 1.0};
    cheap.removal_error = 0;
    CHECK(run({cheap, {b, 1.0}}, target, inf).removed[0] == 1);
    BudgetMesh dear{a, 1.0};
    dear.removal_error = 1.0;
    const CharacterBudget limited = run({dear, {b, 1.0}}, target, 0.5);
    CHECK(limited.removed[0] == 0);
  }
  CHECK(removed >= 2);  // both outcomes were seen
  CHECK(back >= 2);
  // No triangle target: nothing to gain, nothing removed.
  BudgetMesh cheap{a, 1.0};
  cheap.removal_error = 0;
  CHECK(run({cheap, {b, 1.0}}, 0, inf).removed == std::vector<uint8_t>{0, 0});
}

TEST_CASE("character budget: misuse is refused with a message", "[offline][budget][misuse]") {
  const TwoMeshes& m = two_meshes();
  CharacterBudget out;
  std::string message;
  CharacterBudgetJob job;
  CHECK(job.run(&message) == Status::kInvalidArgument);
  CHECK(message.find("no output") != std::string::npos);
  job.out = &out;
  job.meshes = {{m.coarse.data.view(), 0.0}};
  CHECK(job.run(&message) == Status::kInvalidArgument);
  CHECK(message.find("error scale") != std::string::npos);
  job.meshes = {{m.coarse.data.view(), std::numeric_limits<double>::infinity()}};
  CHECK(job.run(&message) == Status::kInvalidArgument);
  BudgetMesh negative{m.coarse.data.view(), 1.0};
  negative.removal_error = -1;
  job.meshes = {negative};
  CHECK(job.run(&message) == Status::kInvalidArgument);
  CHECK(message.find("removal error") != std::string::npos);
  job.meshes = {{ProgressiveMeshView(), 1.0}};
  CHECK(job.run(&message) == Status::kInvalidArgument);
  CHECK(message.find("does not validate") != std::string::npos);
  job.meshes = {{m.coarse.data.view(), 1.0}};
  job.max_error = std::nan("");
  CHECK(job.run(&message) == Status::kInvalidArgument);
  job.max_error = -1;
  CHECK(job.run(&message) == Status::kInvalidArgument);
  CHECK(out.split_counts.empty());  // untouched on failure
  job.max_error = 0;
  job.meshes.clear();
  CHECK(job.run(&message) == Status::kOk);  // no meshes: nothing to do
  CHECK(out.triangle_count == 0);
}
