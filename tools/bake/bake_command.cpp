// SPDX-License-Identifier: MIT
#include "bake_command.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <tbb/global_control.h>

#include <nlohmann/json.hpp>

#include "gltf/gltf_export.h"
#include "gltf/gltf_import.h"
#include "gltf/gltf_io.h"
#include "cli/cli_args.h"
#include "measure/level_errors.h"
#include "memory_budget.h"
#include "cli/progress.h"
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

struct LodReport {
  double ratio = 0;
  uint32_t splits = 0, triangles = 0;
  float error = 0;
};

struct MeshReport {
  std::string name;
  bool skinned = false;
  SimplifyStats stats;
  size_t target = 0;
  std::vector<LodReport> lods;
  double radius = 0;
};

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
uint64_t estimated_peak_bytes(const ImportedScene& scene, const BakeOptions& options, size_t pose_count,
                              uint64_t loaded_bytes, size_t* largest) {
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
    shape.progressive = !options.stream.empty() || !options.lods.empty();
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
  const auto t_start = Clock::now();

  // Load.
  tinygltf::Model model;
  std::vector<std::string> warnings;
  std::string error;
  if (!load_gltf(options.input, &model, &error, &warnings)) return fail(error);
  // Memory: the import's staging first, the bake once the counts are known (below).
  const uint64_t memory_limit = options.max_memory > 0 ? options.max_memory : default_memory_limit();
  uint64_t loaded_bytes = 0;
  for (const tinygltf::Buffer& b : model.buffers) loaded_bytes += b.data.size();
  for (const tinygltf::Image& im : model.images) loaded_bytes += im.image.size();
  if (const uint64_t need = loaded_bytes + import_bytes_estimate(model); need > memory_limit)
    return fail(options.input + ": reading its accessors would need about " + format_bytes(need) +
                ", more than the memory limit of " + format_bytes(memory_limit) + " (--max-memory)");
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

  const bool progressive = !options.stream.empty() || !options.lods.empty();
  size_t largest = 0;
  const uint64_t estimated_bytes = estimated_peak_bytes(scene, options, poses.poses.pose_count, loaded_bytes, &largest);
  if (estimated_bytes > memory_limit) {
    const SkinnedMesh& g = scene.meshes[largest].geometry;
    return fail(options.input + ": the bake would need about " + format_bytes(estimated_bytes) + " (largest mesh '" +
                model.meshes[size_t(scene.meshes[largest].mesh)].name + "', " + std::to_string(g.triangle_count()) +
                " triangles), more than the memory limit of " + format_bytes(memory_limit) +
                " (--max-memory; --method pose or fewer --poses need less)");
  }

  // Simplify each mesh.
  const size_t total_triangles = scene.triangle_count();
  std::vector<SkinnedMesh> simplified(scene.meshes.size());
  std::vector<ProgressiveMeshData> chains(progressive ? scene.meshes.size() : 0);
  std::vector<std::vector<SkinnedMesh>> lod_meshes(scene.meshes.size());
  std::vector<std::vector<LevelError>> tables(scene.meshes.size());  // measured level errors, per mesh
  std::vector<std::vector<double>> coverages(scene.meshes.size());   // MSFT_screencoverage, per mesh
  std::vector<std::vector<double>> lod_errors(scene.meshes.size());  // poselod_lod_errors, per mesh
  std::vector<MeshReport> reports;
  double seconds_weld = 0, seconds_quadrics = 0, seconds_collapse = 0, seconds_progressive = 0, seconds_levels = 0;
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
    if (progressive) job.out_progressive = &chains[i];
    char context[160];
    std::snprintf(context, sizeof(context), "mesh %zu/%zu '%s' (%zu triangles) ", i + 1, scene.meshes.size(),
                  rep.name.c_str(), nt);
    progress.set_context(context);
    std::string message;
    if (job.run(&message) != Status::kOk) return fail(options.input + ": mesh '" + rep.name + "': " + message);
    seconds_weld += rep.stats.seconds_weld;
    seconds_quadrics += rep.stats.seconds_quadrics;
    seconds_collapse += rep.stats.seconds_collapse;
    seconds_progressive += rep.stats.seconds_progressive;
    if (progressive) {
      // The measured error table (and the LOD levels, measured exactly).
      const auto t_levels = Clock::now();
      progress.message(std::string(context) + "measuring level errors");
      LevelErrorOptions lo;
      lo.levels = options.level_error_levels;
      lo.poses = options.level_error_poses;
      for (double r : options.lods) {
        LodReport lod;
        lod.ratio = r;
        lod.splits = chains[i].view().splits_for_triangles(uint32_t(std::llround(r * double(nt))));
        rep.lods.push_back(lod);
        lo.extra_splits.push_back(lod.splits);
      }
      if (!measure_level_errors(chains[i], rep.skinned ? &skin_poses : nullptr, lo, &tables[i], &error))
        return fail(options.input + ": mesh '" + rep.name + "': " + error);
      rep.radius = bounding_radius(src.geometry);
      double previous = kMaxCoverage;
      std::vector<uint32_t> lod_splits;
      for (const LodReport& lod : rep.lods) lod_splits.push_back(lod.splits);
      lod_meshes[i] = level_meshes(chains[i], lod_splits, false);  // one playback for all levels
      if (!rep.lods.empty()) lod_errors[i].push_back(0.0);  // LOD 0, the full mesh
      for (size_t k = 0; k < rep.lods.size(); ++k) {
        LodReport& lod = rep.lods[k];
        lod.error = error_for_splits(tables[i], lod.splits);
        lod.triangles = uint32_t(lod_meshes[i][k].triangle_count());
        // The finer level is drawn down to the coverage at which this one's error projects to
        // lod_pixels (above 1: good enough even with the character larger than the screen).
        const double c = lod.error > 0
                             ? coverage_for_error(rep.radius, lod.error, options.lod_viewport, options.lod_pixels)
                             : kMaxCoverage;
        previous = std::min(previous, std::min(kMaxCoverage, c));
        coverages[i].push_back(previous);
        lod_errors[i].push_back(lod.error);
      }
      if (!rep.lods.empty()) coverages[i].push_back(0.0);
      seconds_levels += seconds(t_levels, Clock::now());
    }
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

  // Write: every output staged, then all renamed into place.
  tinygltf::Model out;
  if (options.lods.empty()) {
    if (!export_scene(model, scene, simplified, &out, &error, &warnings)) return fail(options.input + ": " + error);
  } else {
    if (!export_lod_chain(model, scene, lod_meshes, coverages, lod_errors, &out, &error, &warnings))
      return fail(options.input + ": " + error);
  }
  StagedFiles files;
  std::string bytes;
  if (!serialize_gltf(out, options.output, &bytes, &error) || !files.stage(options.output, bytes, &error)) return fail(error);
  std::string().swap(bytes);  // staged: its memory goes back before the stream is encoded
  out = tinygltf::Model();
  size_t stream_bytes = 0;
  double seconds_encode = 0;
  if (!options.stream.empty()) {
    const auto t_encode = Clock::now();
    std::vector<uint8_t> stream;
    if (!encode_stream(model, scene, chains, tables, options.stream_chunk_bytes, &stream, &error))
      return fail(options.input + ": " + error);
    seconds_encode = seconds(t_encode, Clock::now());
    stream_bytes = stream.size();
    if (!files.stage(options.stream, stream.data(), stream.size(), &error)) return fail(error);
  }
  const auto t_written = Clock::now();

  size_t out_triangles = 0, in_vertices = 0, out_vertices = 0;
  for (const MeshReport& r : reports) {
    out_triangles += r.stats.output_triangle_count;
    in_vertices += r.stats.input_vertex_count;
    out_vertices += r.stats.output_vertex_count;
  }

  std::string report_text;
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
    j["memory"] = {{"estimated_peak_bytes", estimated_bytes}, {"limit_bytes", memory_limit}};
    j["vertices"] = {{"before", in_vertices}, {"after", out_vertices}};
    j["seconds"] = {{"load", seconds(t_start, t_loaded)},
                    {"pose_sampling", seconds(t_loaded, t_posed)},
                    {"weld", seconds_weld},
                    {"quadrics", seconds_quadrics},
                    {"collapse", seconds_collapse},
                    {"progressive", seconds_progressive},
                    {"level_errors", seconds_levels},
                    {"stream_encode", seconds_encode},
                    {"write", seconds(t_simplified, t_written) - seconds_encode},
                    {"total", seconds(t_start, t_written)}};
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
                        {"max_error", r.stats.max_error},
                        {"seconds", {{"quadrics", r.stats.seconds_quadrics}, {"collapse", r.stats.seconds_collapse}}}});
      if (!tables[i].empty()) {
        nlohmann::json levels = nlohmann::json::array();
        for (const LevelError& e : tables[i]) levels.push_back({{"splits", e.splits}, {"triangles", e.triangles}, {"error", e.error}});
        meshes.back()["levels"] = levels;
        meshes.back()["bounding_radius"] = r.radius;
      }
      if (!r.lods.empty()) {
        // min_screen_coverage: the MSFT_screencoverage value of each level (the viewport-height
        // share from which it is drawn; the next level takes over below it).
        nlohmann::json lods = nlohmann::json::array();
        const std::vector<double>& cover = coverages[i];
        lods.push_back({{"level", 0},
                        {"triangles", r.stats.input_triangle_count},
                        {"error", 0.0},
                        {"min_screen_coverage", cover[0]}});
        for (size_t k = 0; k < r.lods.size(); ++k)
          lods.push_back({{"level", k + 1},
                          {"ratio", r.lods[k].ratio},
                          {"triangles", r.lods[k].triangles},
                          {"error", r.lods[k].error},
                          {"min_screen_coverage", cover[k + 1]}});
        meshes.back()["lods"] = lods;
      }
    }
    j["meshes"] = meshes;
    j["warnings"] = warnings;
    if (!options.stream.empty()) j["stream"] = {{"path", options.stream}, {"bytes", stream_bytes}};
    if (!options.lods.empty())
      j["lod_selection"] = {{"pixels", options.lod_pixels}, {"viewport_height", options.lod_viewport}};
    report_text = j.dump(2) + "\n";
    if (options.report != "-" && !files.stage(options.report, report_text, &error)) return fail(error);
  }
  if (!files.commit(&error)) return fail(error);
  if (options.report == "-") std::fwrite(report_text.data(), 1, report_text.size(), stdout);  // --json

  for (const std::string& w : warnings) progress.message("warning: " + w);
  char summary[256];
  if (options.lods.empty()) {
    std::snprintf(summary, sizeof(summary), "%s: %zu -> %zu triangles, %zu -> %zu vertices in %.2f s",
                  options.output.c_str(), total_triangles, out_triangles, in_vertices, out_vertices,
                  seconds(t_start, t_written));
  } else {
    std::snprintf(summary, sizeof(summary), "%s: LOD chain, %zu triangles at LOD0 and %zu levels per mesh, in %.2f s",
                  options.output.c_str(), total_triangles, options.lods.size(), seconds(t_start, t_written));
  }
  progress.message(summary);
  for (size_t i = 0; i < reports.size(); ++i)
    for (size_t k = 0; k < reports[i].lods.size(); ++k) {
      const MeshReport& r = reports[i];
      std::snprintf(summary, sizeof(summary),
                    "  '%s' LOD%zu: %u triangles, pose-aware error %.4g, under %g px once the character is below %.3g "
                    "of the viewport height",
                    r.name.c_str(), k + 1, r.lods[k].triangles, double(r.lods[k].error), double(options.lod_pixels),
                    coverages[i][k]);
      progress.message(summary);
    }
  if (!options.stream.empty()) {
    std::snprintf(summary, sizeof(summary), "%s: %zu bytes, %zu meshes", options.stream.c_str(), stream_bytes,
                  reports.size());
    progress.message(summary);
  }
  return 0;
}

}  // namespace poselod
