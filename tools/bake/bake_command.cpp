// SPDX-License-Identifier: MIT
#include "bake_command.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <tbb/global_control.h>

#include <nlohmann/json.hpp>

#include "../gltf/gltf_export.h"
#include "../gltf/gltf_import.h"
#include "../gltf/gltf_io.h"
#include "progress.h"
#include "poselod/build/pose_set.h"

namespace poselod {
namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

int fail(const std::string& message) {
  std::fprintf(stderr, "poselod: error: %s\n", message.c_str());
  return 1;
}

struct MeshReport {
  std::string name;
  bool skinned = false;
  SimplifyStats stats;
  size_t target = 0;
};

}  // namespace

int run_bake(const BakeOptions& options) {
  std::unique_ptr<tbb::global_control> threads;
  if (options.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, size_t(options.threads));
  Progress progress(options.quiet);
  const auto t_start = Clock::now();

  // Load.
  tinygltf::Model model;
  std::vector<std::string> warnings;
  std::string error;
  if (!load_gltf(options.input, &model, &error, &warnings)) return fail(error);
  ImportedScene scene;
  if (!import_scene(model, &scene, &error)) return fail(options.input + ": " + error);
  warnings.insert(warnings.end(), scene.warnings.begin(), scene.warnings.end());
  const auto t_loaded = Clock::now();

  PoseConfig config;
  if (!options.pose_config.empty() && !load_pose_config(options.pose_config, &config, &error)) return fail(error);

  // Poses (only when something is skinned and the method needs them, or for flip checks).
  bool any_skinned = false;
  for (const MeshSource& m : scene.meshes) any_skinned |= m.skin >= 0;
  PoseSetup poses;
  if (any_skinned) {
    PoseSetupOptions po = options.poses;
    po.config = options.pose_config.empty() ? nullptr : &config;
    if (!setup_poses(scene.skeleton, scene.clips, po, &poses, &error)) return fail(options.input + ": " + error);
    progress.message("poses: " + poses.description);
  }
  const auto t_posed = Clock::now();

  // Simplify each mesh.
  const size_t total_triangles = scene.triangle_count();
  std::vector<SkinnedMesh> simplified(scene.meshes.size());
  std::vector<MeshReport> reports;
  double seconds_quadrics = 0, seconds_collapse = 0;
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const MeshSource& src = scene.meshes[i];
    MeshReport rep;
    rep.name = model.meshes[size_t(src.mesh)].name;
    rep.skinned = src.skin >= 0;
    const size_t nt = src.geometry.triangle_count();
    rep.target = options.triangles > 0
                     ? size_t(std::llround(double(options.triangles) * double(nt) / double(total_triangles)))
                     : size_t(std::llround(options.ratio * double(nt)));
    SkinningPoses skin_poses;
    if (rep.skinned) skin_poses = skinning_poses(scene.skeleton, size_t(src.skin), poses.poses);

    SimplifyJob job;
    job.mesh = &src.geometry;
    job.poses = rep.skinned ? &skin_poses : nullptr;
    job.options.method = rep.skinned ? options.method : Method::kStatic;
    job.options.placement = options.placement;
    job.options.target_triangle_count = rep.target;
    job.options.max_error = options.max_error;
    job.options.influence_cap =
        rep.skinned ? (options.influence_cap > 0 ? std::min(options.influence_cap, src.geometry.influence_count)
                                                 : src.geometry.influence_count)
                    : 1;
    job.options.pose_flip_check = options.pose_flip_check;
    job.options.flip_check_pose_count = options.flip_check_poses;
    job.options.border_weight = options.border_weight;
    job.options.regularize = options.regularize;
    job.options.fold_weight = options.fold_weight;
    job.progress = &Progress::callback;
    job.progress_user = &progress;
    job.out_mesh = &simplified[i];
    job.out_stats = &rep.stats;
    char context[160];
    std::snprintf(context, sizeof(context), "mesh %zu/%zu '%s' (%zu triangles) ", i + 1, scene.meshes.size(),
                  rep.name.c_str(), nt);
    progress.set_context(context);
    std::string message;
    if (job.run(&message) != Status::kOk) return fail(options.input + ": mesh '" + rep.name + "': " + message);
    seconds_quadrics += rep.stats.seconds_quadrics;
    seconds_collapse += rep.stats.seconds_collapse;
    if (!rep.stats.reached_target) {
      char line[256];
      std::snprintf(line, sizeof(line),
                    "mesh '%s': stopped at %zu triangles, target %zu (%s)", rep.name.c_str(),
                    rep.stats.output_triangle_count, rep.target,
                    std::isfinite(options.max_error) && rep.stats.collapse_count > 0 ? "the error limit or no valid collapse left"
                                                                                     : "no valid collapse left");
      warnings.push_back(line);
    }
    reports.push_back(rep);
  }
  progress.set_context("");
  const auto t_simplified = Clock::now();

  // Write.
  tinygltf::Model out;
  if (!export_scene(model, scene, simplified, &out, &error, &warnings)) return fail(options.input + ": " + error);
  if (!save_gltf(out, options.output, &error)) return fail(error);
  const auto t_written = Clock::now();

  for (const std::string& w : warnings) progress.message("warning: " + w);
  size_t out_triangles = 0, in_vertices = 0, out_vertices = 0;
  for (const MeshReport& r : reports) {
    out_triangles += r.stats.output_triangle_count;
    in_vertices += r.stats.input_vertex_count;
    out_vertices += r.stats.output_vertex_count;
  }
  char summary[256];
  std::snprintf(summary, sizeof(summary), "%s: %zu -> %zu triangles, %zu -> %zu vertices in %.2f s", options.output.c_str(),
                total_triangles, out_triangles, in_vertices, out_vertices, seconds(t_start, t_written));
  progress.message(summary);

  if (!options.report.empty()) {
    nlohmann::json j;
    j["input"] = options.input;
    j["output"] = options.output;
    j["method"] = to_string(options.method);
    j["placement"] = to_string(options.placement);
    j["regularize"] = options.regularize;
    j["fold_weight"] = options.fold_weight;
    j["poses"] = {{"count", any_skinned ? poses.poses.pose_count : 0},
                  {"source", poses.source},
                  {"description", poses.description},
                  {"sampler", to_string(options.poses.sampler)},
                  {"seed", options.poses.seed},
                  {"clips", poses.clip_names},
                  {"clip_motion_degrees", poses.clip_motion_degrees},
                  {"humanoid_rig", poses.humanoid}};
    j["triangles"] = {{"before", total_triangles}, {"after", out_triangles}};
    j["vertices"] = {{"before", in_vertices}, {"after", out_vertices}};
    j["seconds"] = {{"load", seconds(t_start, t_loaded)},
                    {"pose_sampling", seconds(t_loaded, t_posed)},
                    {"quadrics", seconds_quadrics},
                    {"collapse", seconds_collapse},
                    {"write", seconds(t_simplified, t_written)},
                    {"total", seconds(t_start, t_written)}};
    nlohmann::json meshes = nlohmann::json::array();
    for (const MeshReport& r : reports) {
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
                        {"max_error", r.stats.max_error},
                        {"seconds", {{"quadrics", r.stats.seconds_quadrics}, {"collapse", r.stats.seconds_collapse}}}});
    }
    j["meshes"] = meshes;
    j["warnings"] = warnings;
    if (!write_file_atomic(options.report, j.dump(2) + "\n", &error)) return fail(error);
  }
  return 0;
}

}  // namespace poselod
