// SPDX-License-Identifier: MIT
#include "poselod/offline/character_budget_job.h"

#include <cmath>
#include <queue>

#include "internal/invalid.h"

namespace poselod {
namespace {

// The next split of one mesh, ordered as the job applies them: larger level error first, then
// the lower mesh index (the split index within a mesh only grows).
struct NextSplit {
  double error;
  uint32_t mesh;
};
struct AppliedLater {
  bool operator()(const NextSplit& a, const NextSplit& b) const {
    if (a.error != b.error) return a.error < b.error;
    return a.mesh > b.mesh;
  }
};

double level_error(const BudgetMesh& m, uint32_t splits) { return double(m.levels.error_at(splits)) * m.error_scale; }

// Splits until every mesh's level error is at most `max_error`.
void apply_error_limit(const std::vector<BudgetMesh>& meshes, double max_error, CharacterBudget* b) {
  for (size_t i = 0; i < meshes.size(); ++i) {
    const ProgressiveMeshView& v = meshes[i].levels;
    uint32_t s = 0;
    if (std::isfinite(max_error)) s = v.splits_for_error(float(max_error / meshes[i].error_scale));
    // The float lookup may round either way: settle it in doubles.
    while (s > 0 && level_error(meshes[i], s - 1) <= max_error) --s;
    while (s < v.split_count && level_error(meshes[i], s) > max_error) ++s;
    b->split_counts[i] = s;
  }
}

}  // namespace

Status CharacterBudgetJob::validate(std::string* out_message) const {
  if (!out) return internal::invalid(out_message, "CharacterBudgetJob: no output");
  if (std::isnan(max_error) || max_error < 0)
    return internal::invalid(out_message, "CharacterBudgetJob: max_error must be a non-negative number");
  for (size_t i = 0; i < meshes.size(); ++i) {
    if (!(meshes[i].error_scale > 0) || !std::isfinite(meshes[i].error_scale))
      return internal::invalid(out_message, "CharacterBudgetJob: mesh " + std::to_string(i) +
                                                " has an error scale that is not positive and finite");
    if (std::isnan(meshes[i].removal_error) || meshes[i].removal_error < 0)
      return internal::invalid(out_message, "CharacterBudgetJob: mesh " + std::to_string(i) +
                                                " has a removal error that is negative or NaN");
    if (meshes[i].levels.validate() != Status::kOk)
      return internal::invalid(out_message, "CharacterBudgetJob: mesh " + std::to_string(i) +
                                                "'s progressive mesh does not validate");
  }
  return Status::kOk;
}

Status CharacterBudgetJob::run(std::string* out_message) const {
  const Status s = validate(out_message);
  if (s != Status::kOk) return s;
  CharacterBudget b;
  b.split_counts.assign(meshes.size(), 0);
  b.removed.assign(meshes.size(), 0);
  apply_error_limit(meshes, max_error, &b);
  for (size_t i = 0; i < meshes.size(); ++i) {
    // Without a triangle target nothing is gained by leaving a mesh out.
    b.removed[i] = target_triangle_count > 0 && std::isfinite(meshes[i].removal_error) &&
                   meshes[i].removal_error <= max_error;
    if (!b.removed[i]) b.triangle_count += meshes[i].levels.triangles_at(b.split_counts[i]);
  }

  // The next step of mesh i: coming back when removed (at the level the error limit needs),
  // else its next split.
  const auto next_key = [&](size_t i) {
    return b.removed[i] ? meshes[i].removal_error : level_error(meshes[i], b.split_counts[i]);
  };
  const auto has_next = [&](size_t i) { return b.removed[i] || b.split_counts[i] < meshes[i].levels.split_count; };
  if (target_triangle_count > 0) {
    std::priority_queue<NextSplit, std::vector<NextSplit>, AppliedLater> queue;
    for (size_t i = 0; i < meshes.size(); ++i)
      if (has_next(i)) queue.push({next_key(i), uint32_t(i)});
    while (!queue.empty()) {
      const NextSplit next = queue.top();
      const ProgressiveMeshView& v = meshes[next.mesh].levels;
      uint32_t& splits = b.split_counts[next.mesh];
      const bool back = b.removed[next.mesh];
      const size_t added = back ? size_t(v.triangles_at(splits)) : size_t(v.triangles_at(splits + 1)) - v.triangles_at(splits);
      if (b.triangle_count + added > target_triangle_count) break;
      queue.pop();
      b.triangle_count += added;
      if (back) b.removed[next.mesh] = 0;
      else ++splits;
      if (has_next(next.mesh)) queue.push({next_key(next.mesh), next.mesh});
    }
  }
  b.reached_target = target_triangle_count == 0 || b.triangle_count <= target_triangle_count;
  b.errors.resize(meshes.size());
  for (size_t i = 0; i < meshes.size(); ++i)
    b.errors[i] = b.removed[i] ? meshes[i].removal_error : level_error(meshes[i], b.split_counts[i]);
  *out = std::move(b);
  return Status::kOk;
}

}  // namespace poselod
