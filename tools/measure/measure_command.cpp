// SPDX-License-Identifier: MIT
#include "measure_command.h"

#include <tbb/global_control.h>

#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli/command_line.h"
#include "gltf/gltf_io.h"
#include "pose_aware_metro.h"
#include "test_poses.h"

namespace poselod {
namespace {

const char* kUsage =
    "usage: poselod measure REF.glb CAND.glb [options]\n"
    "\n"
    "Pose-aware Metro: in every test pose both files are skinned (each with its own weights and\n"
    "inverse bind matrices), points are sampled by area on each surface (plus all vertices), and\n"
    "each is measured to the exact closest point of the other surface (Embree point queries).\n";

nlohmann::json distances_json(const SurfaceDistance& d, double diag) {
  auto side = [&](const OneSidedDistance& s) {
    return nlohmann::json{{"max", s.max}, {"rms", s.rms}, {"mean", s.mean}};
  };
  return {{"hausdorff", d.hausdorff},      {"rms", d.rms},
          {"mean", d.mean},                {"hausdorff_rel", d.hausdorff / diag},
          {"rms_rel", d.rms / diag},       {"mean_rel", d.mean / diag},
          {"ref_to_candidate", side(d.a_to_b)}, {"candidate_to_ref", side(d.b_to_a)}};
}

bool load_scene(const std::string& path, tinygltf::Model* model, ImportedScene* scene, std::string* error) {
  std::vector<std::string> warnings;
  if (!load_gltf(path, model, error, &warnings)) return false;
  if (!import_scene(*model, scene, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

// The reference's poses move the candidate through the joints the two share by name (posed_scene.h).
// False, with the reason, when a pose other than the bind pose is to be measured and they share
// none; a warning (unless `quiet`) when only some of the candidate's joints match.
bool motion_comparable(const std::vector<std::string>& files, const ImportedScene& ref, const ImportedScene& cand,
                       const std::vector<TestPose>& poses, bool quiet, std::string* error) {
  bool moving = false;
  for (const TestPose& p : poses) moving |= !p.bind;
  const size_t ref_joints = joint_count(ref), cand_joints = joint_count(cand), matched = matched_joints(ref, cand);
  if (!moving || ref_joints == 0) return true;
  const std::string bind_only = " (--clips none measures the bind pose alone)";
  if (cand_joints == 0) {
    *error = files[1] + " has no skin, so the poses of " + files[0] + " cannot move it and the motion cannot be compared" +
             bind_only;
    return false;
  }
  if (matched == 0) {
    *error = "no joint of " + files[1] + " has the name of a joint of " + files[0] + " (none of its " +
             std::to_string(cand_joints) + " joints match the reference's " + std::to_string(ref_joints) +
             "), so the motion cannot be compared" + bind_only;
    return false;
  }
  if (matched < cand_joints && !quiet)
    std::fprintf(stderr,
                 "poselod: warning: only %zu of the %zu joints of %s match a joint of %s by name; the others keep their "
                 "rest transforms in every pose\n",
                 matched, cand_joints, files[1].c_str(), files[0].c_str());
  return true;
}

struct MeasureOptions {
  TestPoseOptions poses;
  MetroOptions metro;
  std::string json_path, config_path;
  int threads = 0;
  bool quiet = false;
  std::vector<std::string> files;
};

void declare_measure_options(CommandLine* cli, MeasureOptions* o) {
  TestPoseOptions& poses = o->poses;
  MetroOptions& metro = o->metro;
  cli->positionals(&o->files);
  cli->group("test poses:");
  cli->flag("--no-bind", [&poses] { poses.bind = false; }, "leave out the bind pose  [included]");
  cli->value("--clips", &poses.clips, "all|none|NAME,NAME", "REF's clips to take frames from",
             text("needs all, none or NAME,NAME"));
  cli->value("--frames-per-clip", &poses.frames_per_clip, "N", "frames per clip, at the centres of equal slices",
             integer(1, 10000, "needs an integer in [1, 10000]"));
  cli->each("--anim-from", &poses.anim_from, "FILE", "also retarget FILE's clips by joint name (repeatable)",
            text("needs a file"));
  cli->value("--anim-clips", &poses.anim_clips, "all|NAME,NAME", "which of those clips", text("needs all or NAME,NAME"));
  cli->value("--sampled", &poses.sampled, "N", "poses sampled from the pose model",
             integer(0, 100000, "needs an integer in [0, 100000]"));
  cli->value("--pose-config", &o->config_path, "FILE", "refine that model (see README)", text("needs a file"));
  cli->value("--seed", [&poses, &metro](const std::string& v) { poses.seed = metro.seed = std::stoull(v); }, "S",
             "seed of the sampled poses and of the surface samples", integer(0, SIZE_MAX, "needs a non-negative integer"))
      ->default_str(std::to_string(metro.seed));
  cli->group("measurement:");
  cli->value("--samples", &metro.samples, "N", "area samples per surface and pose",
             integer(1, 100000000, "needs a positive integer"));
  cli->value("--json", &o->json_path, "FILE", "per-pose and aggregate numbers as JSON", text("needs a file"));
  cli->value("--threads", &o->threads, "N", "worker threads, 0 = all", integer(0, 1024, "needs an integer"));
  cli->flag("-q,--quiet", &o->quiet, "only errors");
}

int error_exit(const std::string& error) {
  std::fprintf(stderr, "poselod: error: %s\n", error.c_str());
  return 1;
}

// The JSON's name and folder, before anything is loaded.
bool check_json_output(const MeasureOptions& o, std::string* error) {
  if (o.json_path.empty()) return true;
  std::vector<std::string> inputs = o.files;
  inputs.insert(inputs.end(), o.poses.anim_from.begin(), o.poses.anim_from.end());
  if (!o.config_path.empty()) inputs.push_back(o.config_path);
  return check_outputs("measure", inputs, {{o.json_path, "--json", {}}}, error);
}

void print_measurement(const MeasureOptions& o, const Measurement& m) {
  const double diag = m.diagonal;
  std::printf("%s vs %s: %zu poses, %zu samples per surface, bind-pose diagonal %.6g\n", o.files[0].c_str(),
              o.files[1].c_str(), m.poses.size(), o.metro.samples, diag);
  std::printf("%-28s %12s %12s %12s %12s\n", "pose", "hausdorff %", "rms %", "mean %", "hausdorff");
  for (const PoseDistance& p : m.poses)
    std::printf("%-28s %12.4f %12.4f %12.4f %12.6g\n", p.label.c_str(), 100 * p.distance.hausdorff / diag,
                100 * p.distance.rms / diag, 100 * p.distance.mean / diag, p.distance.hausdorff);
  std::printf("over poses: hausdorff mean %.4f%%  max %.4f%% (%s)  p95 %.4f%%  std %.4f%%;  rms mean %.4f%%\n",
              100 * m.hausdorff_mean / diag, 100 * m.hausdorff_max / diag, m.poses[m.worst_pose].label.c_str(),
              100 * m.hausdorff_p95 / diag, 100 * m.hausdorff_std / diag, 100 * m.rms_mean / diag);
}

bool write_measurement_json(const MeasureOptions& o, const Measurement& m, std::string* error) {
  const double diag = m.diagonal;
  nlohmann::json j;
  j["reference"] = o.files[0];
  j["candidate"] = o.files[1];
  j["diagonal"] = diag;
  j["samples_per_surface"] = o.metro.samples;
  nlohmann::json list = nlohmann::json::array();
  for (const PoseDistance& p : m.poses) {
    nlohmann::json e = distances_json(p.distance, diag);
    e["pose"] = p.label;
    list.push_back(e);
  }
  j["poses"] = list;
  j["aggregate"] = {{"hausdorff_mean", m.hausdorff_mean}, {"hausdorff_max", m.hausdorff_max},
                    {"hausdorff_p95", m.hausdorff_p95},   {"hausdorff_std", m.hausdorff_std},
                    {"rms_mean", m.rms_mean},             {"mean_mean", m.mean_mean},
                    {"worst_pose", m.poses[m.worst_pose].label},
                    {"hausdorff_mean_rel", m.hausdorff_mean / diag}, {"hausdorff_max_rel", m.hausdorff_max / diag},
                    {"hausdorff_p95_rel", m.hausdorff_p95 / diag},   {"hausdorff_std_rel", m.hausdorff_std / diag},
                    {"rms_mean_rel", m.rms_mean / diag}};
  return write_file_atomic(o.json_path, j.dump(2) + "\n", error);
}

int run_measure(MeasureOptions& o) {
  std::string error;
  if (!check_json_output(o, &error)) return error_exit(error);
  std::unique_ptr<tbb::global_control> limit;
  if (o.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, o.threads);

  PoseConfig config;
  if (!o.config_path.empty()) {
    if (!load_pose_config(o.config_path, &config, &error)) return error_exit(error);
    o.poses.config = &config;
  }
  const std::vector<std::string>& files = o.files;
  tinygltf::Model ref_model, cand_model;
  ImportedScene ref, cand;
  std::vector<TestPose> test_poses;
  PoseAwareMetro metro_engine;
  Measurement m;
  if (!load_scene(files[0], &ref_model, &ref, &error) || !load_scene(files[1], &cand_model, &cand, &error) ||
      !make_test_poses(ref, o.poses, &test_poses, &error) ||
      !motion_comparable(files, ref, cand, test_poses, o.quiet, &error) ||
      !metro_engine.init(ref, test_poses, o.metro, &error) || !metro_engine.measure(cand, &m, &error))
    return error_exit(error);
  if (!o.quiet) print_measurement(o, m);
  if (!o.json_path.empty() && !write_measurement_json(o, m, &error)) return error_exit(error);
  return 0;
}

}  // namespace

int measure_main(const std::vector<std::string>& args) {
  MeasureOptions o;
  o.metro.seed = 7;
  CommandLine cli("measure", kUsage);
  declare_measure_options(&cli, &o);
  const int parsed = cli.parse(args);
  if (parsed != 0) return parsed == kHelpShown ? 0 : parsed;
  if (o.files.size() != 2) return cli.usage_error("measure needs REF.glb and CAND.glb");
  return run_measure(o);
}

}  // namespace poselod
