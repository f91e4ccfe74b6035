// SPDX-License-Identifier: MIT
#include "character_budget.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "poselod/offline/character_budget_job.h"

namespace poselod {
namespace {

double scale_of(const Affine3& a) {
  const double s = std::cbrt(std::fabs(a.determinant3()));
  return s > 0 && std::isfinite(s) ? s : 1.0;
}

// The joint (index into the skin) carrying the most weight over the mesh's vertices.
size_t heaviest_joint(const SkinnedMesh& g) {
  std::vector<double> weight(g.joint_count, 0.0);
  for (uint32_t s = 0; s < g.influence_count; ++s)
    for (size_t v = 0; v < g.vertex_count(); ++v)
      if (g.joints[s][v] < weight.size()) weight[g.joints[s][v]] += g.weights[s][v];
  size_t best = 0;
  for (size_t j = 1; j < weight.size(); ++j)
    if (weight[j] > weight[best]) best = j;
  return best;
}

// Why mesh i is at its level: "error_limit" (a coarser level would exceed --max-error), "budget"
// (the character's shared error: coarser levels went to other meshes' larger errors), "locked"
// (at its base, every point locked), "floor" (at its base: no valid collapse left).
std::string stop_reason(const ProgressiveMeshView& levels, const MeshReport& rep, double max_error) {
  if (rep.splits > 0) {
    if (std::isfinite(max_error) && double(levels.error_at(rep.splits - 1)) * rep.error_scale > max_error)
      return "error_limit";
    return "budget";
  }
  if (rep.stats.point_count > 0 && rep.stats.locked_point_count >= rep.stats.point_count) return "locked";
  return "floor";
}

// "'NAME' (B triangles, every point locked)", or with "no valid collapse left" (at its base) or
// "at its simplest", how many of its points are locked and how many vertices lie on shared borders.
std::string floor_label(const MeshReport& rep) {
  char line[200];  // the name apart: a joined mesh's can be long
  if (rep.stop == "locked") {
    std::snprintf(line, sizeof(line), " (%zu triangles, every point locked)", rep.base_triangles);
  } else {
    std::snprintf(line, sizeof(line), " (%zu triangles%s; %zu of %zu points locked, %zu vertices on borders shared with "
                  "other meshes)", rep.base_triangles,
                  rep.stop == "floor" ? ", no valid collapse left" : " at its simplest", rep.stats.locked_point_count,
                  rep.stats.point_count, rep.shared_border);
  }
  return "'" + rep.name + "'" + line;
}

// The meshes holding most of the triangles (at most 8 named, largest first by `count`).
std::string largest_meshes(const BakeResults& r, size_t (*count)(const MeshReport&)) {
  std::vector<const MeshReport*> order;
  for (const MeshReport& rep : r.reports) order.push_back(&rep);
  std::stable_sort(order.begin(), order.end(), [count](const MeshReport* a, const MeshReport* b) { return count(*a) > count(*b); });
  std::string names;
  for (size_t k = 0; k < order.size() && k < 8; ++k) names += std::string(k ? ", " : "") + floor_label(*order[k]);
  if (order.size() > 8) names += ", and " + std::to_string(order.size() - 8) + " more";
  return names;
}

// The warning of a character that stayed above its target: the total, then either the error
// going on would have cost (when the ceiling stopped it) or what the meshes' simplest levels hold
// together, and the meshes holding most of it.
std::string short_of_target(const BakeInput& in, const BakeResults& r, size_t triangles) {
  std::string line = "stopped at " + std::to_string(triangles) + " triangles for a target of " + std::to_string(r.target);
  double next = HUGE_VAL;  // the smallest error of a coarser level of any mesh, world units
  for (size_t i = 0; i < r.reports.size(); ++i)
    if (r.reports[i].splits > 0)
      next = std::min(next, double(r.chains[i].view().error_at(r.reports[i].splits - 1)) * r.reports[i].error_scale);
  if (std::isfinite(in.ceiling) && std::isfinite(next) && next > in.ceiling)
    return line + ": going on would cost " + describe_error(in, next) + ", above " + describe_ceiling(in) +
           "; most triangles are in " + largest_meshes(r, [](const MeshReport& m) { return m.stats.output_triangle_count; });
  size_t bases = 0, at_floor = 0;
  for (const MeshReport& rep : r.reports) bases += rep.base_triangles, at_floor += rep.stop == "locked" || rep.stop == "floor";
  line += ": the meshes' simplest levels hold " + std::to_string(bases) + " triangles together";
  if (at_floor == 1) line += " (1 mesh is at its simplest level)";
  else if (at_floor > 1) line += " (" + std::to_string(at_floor) + " meshes are at their simplest level)";
  if (triangles > bases)  // budget_levels: the meshes that can go further keep their share of the target
    line += ", and the other meshes kept their share of the target rather than go down to their simplest levels";
  return line + "; most in " + largest_meshes(r, [](const MeshReport& m) { return m.base_triangles; });
}

// The warning naming the pieces the budget left out, with what leaving each out cost; empty
// when there are none.
std::string removed_pieces(const BakeResults& r) {
  std::string names;
  size_t n = 0;
  for (const MeshReport& rep : r.reports) {
    if (!rep.removed || n++ >= 8) continue;
    char line[160];
    std::snprintf(line, sizeof(line), "%s'%s' (%zu triangles at its simplest, removal error %.4g)", n > 1 ? ", " : "",
                  rep.name.c_str(), rep.base_triangles, rep.removal_error);
    names += line;
  }
  if (n == 0) return "";
  if (n > 8) names += ", and " + std::to_string(n - 8) + " more";
  return "left out " + std::to_string(n) + " small closed piece" + (n > 1 ? "s" : "") +
         " whose removal costs less than the error the character's budget ends at: " + names + "; --keep-pieces keeps them";
}

// `removal`: small closed pieces may be left out (their removal errors given to the job).
bool run_budget(const BakeResults& r, size_t target, double max_error, bool removal, const std::string& input,
                CharacterBudget* out, std::string* error) {
  CharacterBudgetJob job;
  for (size_t i = 0; i < r.chains.size(); ++i)
    job.meshes.push_back({r.chains[i].view(), r.reports[i].error_scale, removal ? r.reports[i].removal_error : HUGE_VAL});
  job.target_triangle_count = target;
  job.max_error = max_error;
  job.out = out;
  std::string message;
  if (job.run(&message) != Status::kOk) {
    *error = input + ": the character's budget: " + message;
    return false;
  }
  return true;
}

// The target plus, for every mesh whose base holds more triangles than its share of the target
// (its triangles times the target's ratio), that excess.
size_t relaxed_target(const BakeResults& r, size_t target) {
  size_t all = 0, excess = 0;
  for (const ProgressiveMeshData& c : r.chains) all += c.view().triangle_count();
  if (all == 0) return target;
  for (const ProgressiveMeshData& c : r.chains) {
    const ProgressiveMeshView v = c.view();
    const double share = double(target) * double(v.triangle_count()) / double(all);
    if (double(v.triangles_at(0)) > share) excess += size_t(std::ceil(double(v.triangles_at(0)) - share));
  }
  return target + excess;
}

// The budget at `target`; when the bases alone exceed it, the meshes that cannot go below their
// share keep their bases and the others share what is left as if those had taken only their
// share (rather than all going to their bases for a target no level reaches). `reached`: the
// requested target was met.
bool budget_levels(const BakeResults& r, size_t target, double max_error, bool removal, const std::string& input,
                   CharacterBudget* out, bool* reached, std::string* error) {
  if (!run_budget(r, target, max_error, removal, input, out, error)) return false;
  *reached = out->reached_target;
  if (out->reached_target) return true;
  const size_t relaxed = relaxed_target(r, target);
  return relaxed == target || run_budget(r, relaxed, max_error, removal, input, out, error);
}

}  // namespace

bool uses_character_budget(const BakeOptions& options, const ImportedScene& scene) {
  return !options.per_mesh && scene.meshes.size() > 1;
}

double mesh_error_scale(const ImportedScene& scene, size_t i) {
  const MeshSource& src = scene.meshes[i];
  const Skeleton& sk = scene.skeleton;
  if (src.skin < 0 || size_t(src.skin) >= sk.skins.size()) {
    if (src.node < 0 || size_t(src.node) >= sk.nodes.size()) return 1.0;
    return scale_of(sk.rest_global(size_t(src.node)));
  }
  const Skin& skin = sk.skins[size_t(src.skin)];
  const size_t j = heaviest_joint(src.geometry);
  if (j >= skin.joints.size() || j >= skin.inverse_bind.size()) return 1.0;
  return scale_of(sk.rest_global(skin.joints[j]) * skin.inverse_bind[j]);
}

void choose_ceiling(const BakeOptions& options, BakeInput* in) {
  char source[96];
  double fraction = HUGE_VAL;
  if (!std::isnan(options.max_error)) {
    in->ceiling = options.max_error;
    in->ceiling_model_units = options.per_mesh;
    in->ceiling_source = "--max-error";
    return;
  }
  if (!std::isnan(options.max_error_relative)) {
    fraction = options.max_error_relative;
    std::snprintf(source, sizeof(source), "--max-error-relative %g", fraction);
  } else if (!options.per_mesh) {
    fraction = kDefaultMaxErrorRelative;
    std::snprintf(source, sizeof(source), "the default --max-error-relative %g", fraction);
  } else {
    return;  // --per-mesh alone: no ceiling, as before
  }
  in->ceiling = std::isfinite(fraction) && in->diagonal > 0 ? fraction * in->diagonal : HUGE_VAL;
  in->ceiling_source = source;
}

namespace {

// "E" and, when the ceiling is in world units, "P% of the character's size" (else empty).
std::string error_value(const BakeInput& in, double e, std::string* share) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.6g", e);
  share->clear();
  if (in.diagonal > 0 && !in.ceiling_model_units) {
    char s[64];
    std::snprintf(s, sizeof(s), "%.4g%% of the character's size", 100.0 * e / in.diagonal);
    *share = s;
  }
  return text;
}

}  // namespace

std::string describe_ceiling(const BakeInput& in) {
  std::string share;
  const std::string value = error_value(in, in.ceiling, &share);
  return "the error ceiling of " + value + " (" + (share.empty() ? "" : share + "; ") + in.ceiling_source +
         "; --max-error inf lifts it)";
}

std::string describe_error(const BakeInput& in, double e) {
  std::string share;
  const std::string value = error_value(in, e, &share);
  return "an error of " + value + (share.empty() ? "" : " (" + share + ")");
}

size_t character_target(const BakeOptions& options, const ImportedScene& scene) {
  if (options.triangles > 0) return options.triangles;
  return size_t(std::llround(options.ratio * double(scene.triangle_count())));
}

bool apply_character_budget(const BakeOptions& options, BakeInput* in, BakeResults* r, std::string* error) {
  const auto start = std::chrono::steady_clock::now();
  r->character = true;
  r->target = character_target(options, in->scene);
  CharacterBudget budget;
  // With --lods the output is the chain (LOD 0 the full meshes): pieces are left out per level.
  if (!budget_levels(*r, r->target, in->ceiling, options.lods.empty(), options.input, &budget, &r->reached_target,
                     error))
    return false;
  for (size_t i = 0; i < r->reports.size(); ++i) {
    MeshReport& rep = r->reports[i];
    const ProgressiveMeshView levels = r->chains[i].view();
    rep.splits = budget.split_counts[i];
    rep.error = budget.errors[i];
    rep.stats.max_error = double(levels.error_at(rep.splits));
    rep.stats.reached_target = r->reached_target;
    rep.stats.output_triangle_count = levels.triangles_at(rep.splits);
    rep.stop = stop_reason(levels, rep, in->ceiling);
    rep.base_triangles = levels.triangles_at(0);
    rep.shared_border = in->borders.counts[i];
    rep.removed = budget.removed[i];
    if (rep.removed) {  // left out: its removal cost less than the character's error
      rep.stop = "removed";
      rep.stats.output_triangle_count = 0;
      rep.stats.output_vertex_count = 0;
      rep.stats.max_error = rep.removal_error / rep.error_scale;
      continue;
    }
    if (options.lods.empty()) {  // the output is this level (with --lods, the chain's levels)
      r->simplified[i] = level_mesh(r->chains[i], rep.splits);
      rep.stats.output_vertex_count = r->simplified[i].vertex_count();
    }
  }
  if (std::string removed = removed_pieces(*r); !removed.empty()) in->warnings.push_back(removed);
  if (!r->reached_target && options.lods.empty()) in->warnings.push_back(short_of_target(*in, *r, budget.triangle_count));
  r->seconds_budget += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return true;
}

bool character_lod_splits(const BakeOptions& options, const BakeInput& in, const BakeResults& r,
                          std::vector<std::vector<uint32_t>>* splits, std::string* error) {
  splits->assign(r.chains.size(), {});
  for (double ratio : options.lods) {
    CharacterBudget budget;
    const size_t target = size_t(std::llround(ratio * double(in.scene.triangle_count())));
    bool reached = false;
    if (!budget_levels(r, std::max<size_t>(target, 1), HUGE_VAL, true, options.input, &budget, &reached, error))
      return false;
    for (size_t i = 0; i < r.chains.size(); ++i)
      (*splits)[i].push_back(budget.removed[i] ? kRemovedLevel : budget.split_counts[i]);
  }
  return true;
}

}  // namespace poselod
