// SPDX-License-Identifier: MIT
#include "bake_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <tbb/global_control.h>

#include <nlohmann/json.hpp>

#include "gltf/gltf_compress.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "gltf/gltf_io.h"
#include "cli/cli_args.h"
#include "measure/level_errors.h"
#include "memory_budget.h"
#include "cli/progress.h"
#include "bake_state.h"
#include "character_budget.h"
#include "level_samples.h"
#include "small_pieces.h"
#include "stream_export.h"
#include "poselod/offline/pose_set.h"

namespace poselod {
namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// A failed bake: the message goes to `failure` when the caller collects it (batch mode), else to
// stderr as the one-line error. Returns the exit code 1.
int report_failure(const std::string& message, std::string* failure) {
  if (failure)
    *failure = message;
  else
    std::fprintf(stderr, "poselod: error: %s\n", message.c_str());
  return 1;
}

// Screen coverage written for a level that is never distinguishable from the full mesh.
constexpr double kMaxCoverage = 1000.0;

// Half the bind-pose bounding-box diagonal: the bounding sphere radius the LOD coverages use.
double bounding_radius(const SkinnedMesh& m) {
  if (m.vertex_count() == 0) return 0;
  double lo[3] = {m.x[0], m.y[0], m.z[0]}, hi[3] = {m.x[0], m.y[0], m.z[0]};
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const double p[3] = {m.x[v], m.y[v], m.z[v]};
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  }
  return 0.5 * std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

// The bake's estimated peak (memory_budget.h): the loaded file and scene, every mesh's result kept
// until the outputs are written, the largest single mesh's working set (its index in `largest`),
// and the writing of the outputs.
uint64_t estimated_peak_bytes(const ImportedScene& scene, const BakeOptions& options, bool character,
                              size_t pose_count, uint64_t loaded_bytes, size_t* largest) {
  uint64_t kept = 2 * loaded_bytes, working = 0;
  *largest = 0;
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const SkinnedMesh& g = scene.meshes[i].geometry;
    const bool skinned = scene.meshes[i].skin >= 0;
    BakeShape shape;
    shape.triangles = g.triangle_count();
    shape.vertices = g.vertex_count();
    shape.influence_slots = skinned ? g.influence_count : 0;
    shape.quadric_slices = skinned && options.method == Method::kDsd ? std::max<size_t>(1, pose_count) : 1;
    for (const VertexAttribute& a : g.attributes) shape.float_stride += a.component_count;
    shape.progressive = !options.stream.empty() || !options.lods.empty() || character;
    for (double r : options.lods) shape.lod_fraction += r;
    kept += bake_result_bytes(shape, options.ratio);
    const uint64_t w = bake_working_bytes(shape);
    if (w > working) working = w, *largest = i;
  }
  // Writing: the output's buffer, its serialized bytes and their staged copy, each about the
  // input's data scaled by what is written (the kept level, or the original and every LOD).
  double written = options.lods.empty() ? std::max(0.1, options.ratio) : 1.0;
  for (double r : options.lods) written += r;
  return kept + uint64_t(3.0 * written * double(loaded_bytes)) + working;
}

struct BakeTimes {
  Clock::time_point start, loaded, posed, simplified, written;
};

// Reads and imports the input, within the memory limit.
bool load_input(const BakeOptions& options, BakeInput* in, std::string* error) {
  if (!load_gltf(options.input, &in->model, error, &in->warnings)) return false;
  // Memory: the import's staging first, the bake once the counts are known (check_memory).
  in->memory_limit = options.max_memory > 0 ? options.max_memory : default_memory_limit();
  for (const tinygltf::Buffer& b : in->model.buffers) in->loaded_bytes += b.data.size();
  for (const tinygltf::Image& im : in->model.images) in->loaded_bytes += im.image.size();
  if (const uint64_t need = in->loaded_bytes + import_bytes_estimate(in->model); need > in->memory_limit) {
    *error = options.input + ": reading its accessors would need about " + format_bytes(need) +
             ", more than the memory limit of " + format_bytes(in->memory_limit) + " (--max-memory)";
    return false;
  }
  if (!import_scene(in->model, &in->scene, error)) {
    *error = options.input + ": " + *error;
    return false;
  }
  in->warnings.insert(in->warnings.end(), in->scene.warnings.begin(), in->scene.warnings.end());
  in->borders = find_shared_borders(in->scene);
  in->diagonal = in->borders.diagonal;
  // With the character's budget, pieces that meet are joined: their borders collapse together.
  in->character = uses_character_budget(options, in->scene);
  if (in->character) join_pieces(&in->scene, &in->borders, &in->joins);
  choose_ceiling(options, in);
  in->level_samples = level_sample_counts(in->scene, LevelErrorOptions().samples);
  return true;
}

// The pose distribution: only when something is skinned (the methods and the flip checks use it).
bool choose_poses(const BakeOptions& options, Progress& progress, BakeInput* in, std::string* error) {
  if (!options.pose_config.empty() && !load_pose_config(options.pose_config, &in->config, error)) return false;
  for (const MeshSource& m : in->scene.meshes) in->any_skinned |= m.skin >= 0;
  if (!in->any_skinned) return true;
  PoseSetupOptions po = options.poses;
  po.config = options.pose_config.empty() ? nullptr : &in->config;
  if (!setup_poses(in->scene.skeleton, in->scene.clips, po, &in->poses, error)) {
    *error = options.input + ": " + *error;
    return false;
  }
  progress.message("poses: " + in->poses.description);
  for (size_t s = 0; s < in->scene.skeleton.skins.size(); ++s)
    in->skin_poses.push_back(skinning_poses(in->scene.skeleton, s, in->poses.poses));
  return true;
}

// Refuses, before the large allocations, a bake estimated above the memory limit.
bool check_memory(const BakeOptions& options, BakeInput* in, std::string* error) {
  size_t largest = 0;
  in->estimated_bytes =
      estimated_peak_bytes(in->scene, options, in->character, in->poses.poses.pose_count, in->loaded_bytes, &largest);
  if (in->estimated_bytes <= in->memory_limit) return true;
  const SkinnedMesh& g = in->scene.meshes[largest].geometry;
  *error = options.input + ": the bake would need about " + format_bytes(in->estimated_bytes) + " (largest mesh '" +
           bake_mesh_name(in->model, in->scene, in->joins, largest) + "', " + std::to_string(g.triangle_count()) +
           " triangles), more than the memory limit of " + format_bytes(in->memory_limit) +
           " (--max-memory; --method pose or fewer --poses need less)";
  return false;
}

// The simplifier's settings for one mesh (static for a mesh without a skin).
SimplifyOptions simplify_options(const BakeOptions& options, const MeshSource& src, size_t target, double max_error) {
  const bool skinned = src.skin >= 0;
  SimplifyOptions so;
  so.method = skinned ? options.method : Method::kStatic;
  so.placement = options.placement;
  so.target_triangle_count = target;
  so.max_error = max_error;
  so.influence_cap = skinned ? (options.influence_cap > 0 ? std::min(options.influence_cap, src.geometry.influence_count)
                                                          : src.geometry.influence_count)
                             : 1;
  so.pose_flip_check = options.pose_flip_check;
  so.flip_check_pose_count = options.flip_check_poses;
  so.border_weight = options.border_weight;
  so.regularize = options.regularize;
  so.pose_norm = options.pose_norm;
  so.fold_weight = options.fold_weight;
  return so;
}

// Mesh i's measured error table, its --lods levels (measured exactly) and their coverages.
// `lod_splits`: each --lods level's splits of this mesh (the character's budget; kRemovedLevel
// where the level leaves it out), or null for the level holding that ratio of this mesh's own
// triangles.
bool measure_levels(const BakeOptions& options, const BakeInput& in, const SkinningPoses* skin_poses, size_t i,
                    const std::vector<uint32_t>* lod_splits, MeshReport* rep, BakeResults* r, std::string* error) {
  const auto t_levels = Clock::now();
  const MeshSource& src = in.scene.meshes[i];
  const size_t nt = src.geometry.triangle_count();
  LevelErrorOptions lo;
  lo.levels = options.level_error_levels;
  lo.poses = options.level_error_poses;
  lo.vertex_samples = lo.samples;  // every mesh probes its vertices as a whole character would
  lo.samples = in.level_samples[i];
  for (size_t k = 0; k < options.lods.size(); ++k) {
    LodReport lod;
    lod.ratio = options.lods[k];
    lod.splits = lod_splits ? (*lod_splits)[k]
                            : r->chains[i].view().splits_for_triangles(uint32_t(std::llround(lod.ratio * double(nt))));
    lod.removed = lod.splits == kRemovedLevel;
    if (lod.removed) lod.splits = 0;
    else lo.extra_splits.push_back(lod.splits);
    rep->lods.push_back(lod);
  }
  if (!measure_level_errors(r->chains[i], skin_poses, lo, &r->tables[i], error)) {
    *error = options.input + ": mesh '" + rep->name + "': " + *error;
    return false;
  }
  rep->radius = bounding_radius(src.geometry);
  // A level with the splits of the one before (LOD 0: all of them), or left out like the one
  // before, would be the same mesh again: it is not written (the report and the summary say so).
  std::vector<uint32_t> splits;
  uint32_t finer = r->chains[i].split_count;
  bool finer_removed = false;
  size_t written = 0;
  for (LodReport& lod : rep->lods) {
    lod.duplicate = lod.removed ? finer_removed : !finer_removed && lod.splits == finer;
    if (lod.duplicate) continue;
    ++written;
    if (!lod.removed) splits.push_back(lod.splits), finer = lod.splits;
    finer_removed = lod.removed;
  }
  // One playback for all drawn levels; a level that leaves the mesh out is an empty mesh.
  std::vector<SkinnedMesh> drawn = level_meshes(r->chains[i], splits, false);
  r->lod_meshes[i].clear();
  for (size_t k = 0, d = 0; k < rep->lods.size(); ++k) {
    if (rep->lods[k].duplicate) continue;
    r->lod_meshes[i].push_back(rep->lods[k].removed ? SkinnedMesh() : std::move(drawn[d++]));
  }
  if (written == 0) {
    for (LodReport& lod : rep->lods) lod.triangles = r->chains[i].view().triangle_count();
    r->seconds_levels += seconds(t_levels, Clock::now());
    return true;
  }
  r->lod_errors[i].push_back(0.0);  // LOD 0, the full mesh
  double previous = kMaxCoverage;
  size_t level = 0;
  float coarsest = 0;  // the errors never decrease towards the coarse end
  for (LodReport& lod : rep->lods) {
    // Left out: its error is what not drawing it costs (model units), at least the finer level's.
    lod.error = lod.removed ? std::max(coarsest, float(rep->removal_error / rep->error_scale))
                            : error_for_splits(r->tables[i], lod.splits);
    coarsest = std::max(coarsest, lod.error);
    if (lod.duplicate) {
      lod.triangles = lod.removed ? 0 : r->chains[i].view().triangles_at(lod.splits);
      continue;
    }
    lod.triangles = uint32_t(r->lod_meshes[i][level++].triangle_count());
    // The finer level is drawn down to the coverage at which this one's error projects to
    // lod_pixels (above 1: good enough even with the character larger than the screen).
    const double c = lod.error > 0 ? coverage_for_error(rep->radius, lod.error, options.lod_viewport, options.lod_pixels)
                                   : kMaxCoverage;
    previous = std::min(previous, std::min(kMaxCoverage, c));
    r->coverages[i].push_back(previous);
    r->lod_errors[i].push_back(lod.error);
  }
  r->coverages[i].push_back(0.0);
  r->seconds_levels += seconds(t_levels, Clock::now());
  return true;
}

// The bake's poses as skinning matrices of mesh `src`'s skin, or null for a static mesh.
const SkinningPoses* skin_poses_of(const BakeInput& in, const MeshSource& src) {
  return src.skin >= 0 && size_t(src.skin) < in.skin_poses.size() ? &in.skin_poses[size_t(src.skin)] : nullptr;
}

// Simplifies mesh i (and with --stream or --lods keeps its whole collapse sequence and measures
// its levels); a target it could not reach becomes a warning.
// With the character's budget (character_budget.h) the mesh is collapsed to its base with the
// whole sequence kept, and its level is chosen and measured once every mesh is done.
bool bake_mesh(const BakeOptions& options, size_t i, Progress& progress, BakeInput* in, BakeResults* r,
               std::string* error) {
  const MeshSource& src = in->scene.meshes[i];
  const bool character = in->character;
  const bool progressive = !options.stream.empty() || !options.lods.empty() || character;
  MeshReport rep;
  rep.name = bake_mesh_name(in->model, in->scene, in->joins, i);
  rep.error_scale = mesh_error_scale(in->scene, i);
  rep.skinned = src.skin >= 0;
  const size_t nt = src.geometry.triangle_count();
  rep.target = options.triangles > 0
                   ? size_t(std::llround(double(options.triangles) * double(nt) / double(in->scene.triangle_count())))
                   : size_t(std::llround(options.ratio * double(nt)));
  const SkinningPoses* skin_poses = rep.skinned ? skin_poses_of(*in, src) : nullptr;

  SimplifyJob job;
  job.mesh = &src.geometry;
  job.poses = skin_poses;
  // The ceiling in this mesh's model units; with the character's budget it applies to the levels.
  const double ceiling = in->ceiling_model_units ? in->ceiling : in->ceiling / rep.error_scale;
  job.options = simplify_options(options, src, character ? 0 : rep.target, character ? HUGE_VAL : ceiling);
  const std::vector<uint8_t>& locked = in->borders.locked[i];
  if (std::find(locked.begin(), locked.end(), 1) != locked.end()) job.locked_vertices = locked;
  job.progress = &Progress::callback;
  job.progress_user = &progress;
  job.out_mesh = &r->simplified[i];
  job.out_stats = &rep.stats;
  if (progressive) job.out_progressive = &r->chains[i];
  char context[160];
  std::snprintf(context, sizeof(context), "mesh %zu/%zu '%s' (%zu triangles) ", i + 1, in->scene.meshes.size(),
                rep.name.c_str(), nt);
  progress.set_context(context);
  std::string message;
  if (job.run(&message) != Status::kOk) {
    *error = options.input + ": mesh '" + rep.name + "': " + message;
    return false;
  }
  r->seconds_weld += rep.stats.seconds_weld;
  r->seconds_quadrics += rep.stats.seconds_quadrics;
  r->seconds_collapse += rep.stats.seconds_collapse;
  r->seconds_progressive += rep.stats.seconds_progressive;
  if (character) {
    // A small closed piece may be left out of the simplified glTF (small_pieces.h).
    if (!options.keep_pieces && (!in->joins.joined() || in->joins.members[i].size() == 1))
      rep.removal_error = removal_error(*in, i, skin_poses);
    r->reports.push_back(rep);
    return true;
  }
  if (progressive) {
    progress.message(std::string(context) + "measuring level errors");
    if (!measure_levels(options, *in, skin_poses, i, nullptr, &rep, r, error)) return false;
  }
  if (!rep.stats.reached_target) {
    std::string line = "mesh '" + rep.name + "': stopped at " + std::to_string(rep.stats.output_triangle_count) +
                       " triangles, target " + std::to_string(rep.target);
    if (rep.stats.stopped_error > 0)  // the ceiling stopped it: what going on would have cost
      line += ": the next collapse would cost " +
              describe_error(*in, in->ceiling_model_units ? rep.stats.stopped_error : rep.stats.stopped_error * rep.error_scale) +
              ", above " + describe_ceiling(*in);
    else
      line += " (no valid collapse left)";
    in->warnings.push_back(line);
  }
  r->reports.push_back(rep);
  return true;
}

// The character's budget over the meshes bake_mesh collapsed to their bases: each mesh's level,
// then (with --stream or --lods) the measured level errors and the --lods levels under the same
// budget. Without either, the collapse sequences are dropped once the levels are taken.
bool bake_character_levels(const BakeOptions& options, Progress& progress, BakeInput* in, BakeResults* r,
                           std::string* error) {
  progress.message("choosing every mesh's level under the character's budget");
  if (!apply_character_budget(options, in, r, error)) return false;
  if (options.stream.empty() && options.lods.empty()) {
    std::vector<ProgressiveMeshData>().swap(r->chains);
    return true;
  }
  std::vector<std::vector<uint32_t>> lod_splits;
  if (!character_lod_splits(options, *in, *r, &lod_splits, error)) return false;
  for (size_t i = 0; i < in->scene.meshes.size(); ++i) {
    const MeshSource& src = in->scene.meshes[i];
    progress.message("mesh '" + r->reports[i].name + "': measuring level errors");
    if (!measure_levels(options, *in, skin_poses_of(*in, src), i, &lod_splits[i], &r->reports[i], r, error))
      return false;
  }
  return true;
}

// Stages the glTF (the simplified meshes or the LOD chain) and the stream; nothing is in place
// until the caller commits.
bool stage_outputs(const BakeOptions& options, BakeInput* in, BakeResults* r, StagedFiles* files, std::string* error) {
  tinygltf::Model out;
  bool exported = false;
  if (in->joins.joined()) {  // joined pieces back into the file's meshes (join_pieces.h)
    PieceOutputs po = split_results(in->model, in->joins, r);
    exported = options.lods.empty()
                   ? export_scene(in->model, in->joins.file, po.simplified, &out, error, &in->warnings, &po.removed)
                   : export_lod_chain(in->model, in->joins.file, po.lod_meshes, po.coverages, po.lod_errors, &out,
                                      error, &in->warnings);
  } else {
    std::vector<uint8_t> removed;
    for (const MeshReport& rep : r->reports) removed.push_back(rep.removed);
    exported = options.lods.empty()
                   ? export_scene(in->model, in->scene, r->simplified, &out, error, &in->warnings, &removed)
                   : export_lod_chain(in->model, in->scene, r->lod_meshes, r->coverages, r->lod_errors, &out, error,
                                      &in->warnings);
  }
  if (!exported) {
    *error = options.input + ": " + *error;
    return false;
  }
  GltfCompression compression;
  compression.quantize = options.quantize;
  compression.compress = options.compress;
  if (!compress_gltf(&out, compression, error)) {
    *error = options.output + ": " + *error;
    return false;
  }
  std::string bytes;
  if (!serialize_gltf(out, options.output, &bytes, error) || !files->stage(options.output, bytes, error)) return false;
  std::string().swap(bytes);  // staged: its memory goes back before the stream is encoded
  out = tinygltf::Model();
  if (!options.stream.empty()) {
    const auto t_encode = Clock::now();
    std::vector<uint8_t> stream;
    std::vector<std::string> names;
    std::vector<double> scales;
    std::vector<const SkinningPoses*> poses;
    for (const MeshReport& rep : r->reports) names.push_back(rep.name), scales.push_back(rep.error_scale);
    for (const MeshSource& src : in->scene.meshes) poses.push_back(src.skin >= 0 ? skin_poses_of(*in, src) : nullptr);
    if (!encode_stream(in->model, in->scene, names, scales, poses, r->chains, r->tables, options.stream_chunk_bytes, options.stream_quantization, &stream,
                       error)) {
      *error = options.input + ": " + *error;
      return false;
    }
    r->seconds_encode = seconds(t_encode, Clock::now());
    r->stream_bytes = stream.size();
    if (!files->stage(options.stream, stream.data(), stream.size(), error)) return false;
  }
  return true;
}

// Triangles and vertices over all meshes, before and after.
struct BakeTotals {
  size_t triangles_before = 0, triangles_after = 0, vertices_before = 0, vertices_after = 0;
};

BakeTotals totals(const BakeInput& in, const BakeResults& r) {
  BakeTotals t;
  t.triangles_before = in.scene.triangle_count();
  for (const MeshReport& m : r.reports) {
    t.triangles_after += m.stats.output_triangle_count;
    t.vertices_before += m.stats.input_vertex_count;
    t.vertices_after += m.stats.output_vertex_count;
  }
  return t;
}

// The --report JSON: settings, counts, timings per phase, each mesh's levels and LODs, warnings.
std::string report_json(const BakeOptions& options, const BakeInput& in, const BakeResults& results, const BakeTimes& t) {
  const std::vector<MeshReport>& reports = results.reports;
  const BakeTotals sum = totals(in, results);
  nlohmann::json j;
  j["input"] = options.input;
  j["output"] = options.output;
  j["method"] = to_string(options.method);
  j["placement"] = to_string(options.placement);
  j["regularize"] = options.regularize;
  j["pose_norm"] = options.pose_norm;
  j["fold_weight"] = options.fold_weight;
  j["poses"] = {{"count", in.any_skinned ? in.poses.poses.pose_count : 0},
                {"source", in.poses.source},
                {"description", in.poses.description},
                {"sampler", to_string(options.poses.sampler)},
                {"seed", options.poses.seed},
                {"clips", in.poses.clip_names},
                {"clip_motion_degrees", in.poses.clip_motion_degrees},
                {"humanoid_rig", in.poses.humanoid}};
  j["triangles"] = {{"before", sum.triangles_before}, {"after", sum.triangles_after}};
  j["budget"] = {{"mode", results.character ? "character" : "per_mesh"}};
  if (results.character)
    j["budget"].update({{"target_triangles", results.target}, {"reached_target", results.reached_target}});
  // The error ceiling: null when there is none.
  j["budget"]["max_error"] = std::isfinite(in.ceiling) ? nlohmann::json(in.ceiling) : nlohmann::json(nullptr);
  j["budget"]["max_error_units"] = in.ceiling_model_units ? "model" : "world";
  if (!in.ceiling_source.empty()) j["budget"]["max_error_source"] = in.ceiling_source;
  j["budget"]["diagonal"] = in.diagonal;
  j["memory"] = {{"estimated_peak_bytes", in.estimated_bytes}, {"limit_bytes", in.memory_limit}};
  j["vertices"] = {{"before", sum.vertices_before}, {"after", sum.vertices_after}};
  j["seconds"] = {{"load", seconds(t.start, t.loaded)},
                  {"pose_sampling", seconds(t.loaded, t.posed)},
                  {"weld", results.seconds_weld},
                  {"quadrics", results.seconds_quadrics},
                  {"collapse", results.seconds_collapse},
                  {"progressive", results.seconds_progressive},
                  {"budget", results.seconds_budget},
                  {"level_errors", results.seconds_levels},
                  {"stream_encode", results.seconds_encode},
                  {"write", seconds(t.simplified, t.written) - results.seconds_encode},
                  {"total", seconds(t.start, t.written)}};
  nlohmann::json meshes = nlohmann::json::array();
  for (size_t i = 0; i < reports.size(); ++i) {
    const MeshReport& r = reports[i];
    meshes.push_back({{"name", r.name},
                      {"skinned", r.skinned},
                      {"method", to_string(r.skinned ? options.method : Method::kStatic)},
                      {"triangles", {{"before", r.stats.input_triangle_count}, {"after", r.stats.output_triangle_count}}},
                      {"vertices", {{"before", r.stats.input_vertex_count}, {"after", r.stats.output_vertex_count}}},
                      {"target_triangles", r.target},
                      {"reached_target", r.stats.reached_target},
                      {"collapses", r.stats.collapse_count},
                      {"points", r.stats.point_count},
                      {"locked_points", r.stats.locked_point_count},
                      {"shared_border_vertices", in.borders.counts[i]},
                      {"max_error", r.stats.max_error},
                      {"seconds", {{"quadrics", r.stats.seconds_quadrics}, {"collapse", r.stats.seconds_collapse}}}});
    if (results.character) {
      // The level the character's budget gave this mesh: its error in world units, and why.
      nlohmann::json& m = meshes.back();
      m.erase("target_triangles");
      m["splits"] = r.splits;
      m["error"] = r.error;
      m["error_scale"] = r.error_scale;
      m["stop"] = r.stop;
      if (std::isfinite(r.removal_error)) m["removal_error"] = r.removal_error;  // a small closed piece
      if (r.removed) m["removed"] = true;
      if (!r.pieces.empty()) {  // the file's meshes joined into this one (join_pieces.h)
        nlohmann::json pieces = nlohmann::json::array();
        for (const PieceReport& p : r.pieces)
          pieces.push_back({{"name", p.name}, {"triangles", {{"before", p.triangles_before}, {"after", p.triangles_after}}}});
        m["pieces"] = pieces;
      }
    }
    if (!results.tables[i].empty()) {
      nlohmann::json levels = nlohmann::json::array();
      for (const LevelError& e : results.tables[i]) levels.push_back({{"splits", e.splits}, {"triangles", e.triangles}, {"error", e.error}});
      meshes.back()["levels"] = levels;
      meshes.back()["bounding_radius"] = r.radius;
    }
    if (!r.lods.empty()) {
      // min_screen_coverage: the MSFT_screencoverage value of each level (the viewport-height
      // share from which it is drawn; the next level takes over below it).
      nlohmann::json lods = nlohmann::json::array();
      // A level equal to the finer one is listed with "duplicate": true and no coverage (not written).
      const std::vector<double>& cover = results.coverages[i];
      size_t written = 0;
      lods.push_back({{"level", 0}, {"triangles", r.stats.input_triangle_count}, {"error", 0.0}});
      if (!cover.empty()) lods.back()["min_screen_coverage"] = cover[written++];
      for (size_t k = 0; k < r.lods.size(); ++k) {
        lods.push_back({{"level", k + 1},
                        {"ratio", r.lods[k].ratio},
                        {"triangles", r.lods[k].triangles},
                        {"error", r.lods[k].error}});
        if (r.lods[k].removed) lods.back()["removed"] = true;
        if (r.lods[k].duplicate) lods.back()["duplicate"] = true;
        else lods.back()["min_screen_coverage"] = cover[written++];
      }
      meshes.back()["lods"] = lods;
    }
  }
  j["meshes"] = meshes;
  j["warnings"] = in.warnings;
  if (!options.stream.empty()) j["stream"] = {{"path", options.stream}, {"bytes", results.stream_bytes}};
  if (!options.lods.empty())
    j["lod_selection"] = {{"pixels", options.lod_pixels}, {"viewport_height", options.lod_viewport}};
  return j.dump(2) + "\n";
}

// The lines on stderr after a bake: the totals, each LOD's error and coverage, the stream's size.
void print_summary(const BakeOptions& options, const BakeInput& in, const BakeResults& results, const BakeTimes& t,
                   Progress& progress) {
  const std::vector<MeshReport>& reports = results.reports;
  const BakeTotals sum = totals(in, results);
  char summary[256];
  if (options.lods.empty()) {
    std::snprintf(summary, sizeof(summary), "%s: %zu -> %zu triangles, %zu -> %zu vertices in %.2f s",
                  options.output.c_str(), sum.triangles_before, sum.triangles_after, sum.vertices_before,
                  sum.vertices_after, seconds(t.start, t.written));
  } else {
    std::snprintf(summary, sizeof(summary), "%s: LOD chain, %zu triangles at LOD0 and %zu levels per mesh, in %.2f s",
                  options.output.c_str(), sum.triangles_before, options.lods.size(), seconds(t.start, t.written));
  }
  progress.message(summary);
  for (size_t i = 0; i < reports.size(); ++i) {
    const MeshReport& r = reports[i];
    size_t written = 0;
    for (size_t k = 0; k < r.lods.size(); ++k) {
      // The mesh's name apart: a joined mesh's can be long.
      if (r.lods[k].duplicate && r.lods[k].removed)
        std::snprintf(summary, sizeof(summary), "LOD%zu: left out as in LOD%zu, not written", k + 1, k);
      else if (r.lods[k].duplicate)
        std::snprintf(summary, sizeof(summary), "LOD%zu: the same %u triangles as LOD%zu, not written", k + 1,
                      r.lods[k].triangles, k);
      else if (r.lods[k].removed)
        std::snprintf(summary, sizeof(summary),
                      "LOD%zu: left out (a small closed piece; not drawing it costs %.4g, under %g px once the "
                      "character is below %.3g of the viewport height; --keep-pieces keeps it)",
                      k + 1, double(r.lods[k].error), double(options.lod_pixels), results.coverages[i][written++]);
      else
        std::snprintf(summary, sizeof(summary),
                      "LOD%zu: %u triangles, pose-aware error %.4g, under %g px once the character is below %.3g of "
                      "the viewport height",
                      k + 1, r.lods[k].triangles, double(r.lods[k].error), double(options.lod_pixels),
                      results.coverages[i][written++]);
      progress.message("  '" + r.name + "' " + summary);
    }
  }
  if (!options.stream.empty()) {
    std::snprintf(summary, sizeof(summary), "%s: %zu bytes, %zu meshes", options.stream.c_str(), results.stream_bytes,
                  reports.size());
    progress.message(summary);
  }
}

}  // namespace

bool check_bake_outputs(const BakeOptions& options, std::string* error) {
  std::vector<std::string> inputs = {options.input};
  if (!options.pose_config.empty()) inputs.push_back(options.pose_config);
  std::vector<OutputFile> outputs = {{options.output, "-o", {".glb", ".gltf"}}};
  if (!options.stream.empty()) outputs.push_back({options.stream, "--stream", {".plod"}});
  if (!options.report.empty() && options.report != "-") outputs.push_back({options.report, "--report", {}});
  return check_outputs("bake", inputs, outputs, error);
}

int run_bake(const BakeOptions& options, std::string* failure) {
  auto fail = [failure](const std::string& message) { return report_failure(message, failure); };
  // The outputs' names and folders, before anything is loaded.
  if (std::string problem; !check_bake_outputs(options, &problem)) return fail(problem);
  std::unique_ptr<tbb::global_control> threads;
  if (options.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, size_t(options.threads));
  Progress progress(options.quiet);
  BakeTimes t;
  t.start = Clock::now();
  std::string error;

  BakeInput in;
  if (!load_input(options, &in, &error)) return fail(error);
  t.loaded = Clock::now();
  if (!choose_poses(options, progress, &in, &error)) return fail(error);
  t.posed = Clock::now();
  if (!check_memory(options, &in, &error)) return fail(error);

  const size_t mesh_count = in.scene.meshes.size();
  const bool progressive = !options.stream.empty() || !options.lods.empty();
  BakeResults r;
  r.simplified.resize(mesh_count);
  r.lod_meshes.resize(mesh_count);
  r.tables.resize(mesh_count);
  r.coverages.resize(mesh_count);
  r.lod_errors.resize(mesh_count);
  const bool character = in.character;
  r.chains.resize(progressive || character ? mesh_count : 0);
  for (size_t i = 0; i < mesh_count; ++i)
    if (!bake_mesh(options, i, progress, &in, &r, &error)) return fail(error);
  progress.set_context("");
  if (character && !bake_character_levels(options, progress, &in, &r, &error)) return fail(error);
  t.simplified = Clock::now();

  // Write: every output staged, then all renamed into place.
  StagedFiles files;
  if (!stage_outputs(options, &in, &r, &files, &error)) return fail(error);
  t.written = Clock::now();
  std::string report_text;
  if (!options.report.empty()) {
    report_text = report_json(options, in, r, t);
    if (options.report != "-" && !files.stage(options.report, report_text, &error)) return fail(error);
  }
  if (!files.commit(&error)) return fail(error);
  if (options.report == "-") std::fwrite(report_text.data(), 1, report_text.size(), stdout);  // --json

  for (const std::string& w : in.warnings) progress.message("warning: " + w);
  print_summary(options, in, r, t, progress);
  return 0;
}

}  // namespace poselod
