// SPDX-License-Identifier: MIT
#include "demo_command.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "procedural/procedural_gltf.h"
#include "procedural/procedural_rig.h"
#include "bake/bake_command.h"
#include "gltf/gltf_io.h"
#include "measure/pose_aware_metro.h"
#include "measure/test_poses.h"
#include "preview/preview_command.h"

namespace poselod {

const char* kDemoHelp =
    "usage: poselod demo [DIR] [options]\n"
    "\n"
    "Writes the procedural demo character to DIR/figure.glb (default DIR: out) and bakes it to 10%\n"
    "of its triangles with the methods dsd (the default, DIR/figure_dsd.glb), pose\n"
    "(DIR/figure_pose.glb) and static (DIR/figure_static.glb), with a JSON report for each\n"
    "(DIR/*.report.json); a glTF LOD chain at 50, 25, 10 and 3% linked with MSFT_lod\n"
    "(DIR/figure_lods.glb) and the progressive stream (DIR/figure.plod); then pictures of the\n"
    "original and the three 10% bakes in the bind pose, a crouch and a walk\n"
    "(DIR/figure_{flat,random,area,error}.png) and their pose-aware error in the bind pose, 8\n"
    "frames of each clip and 16 sampled poses (DIR/figure_measure.txt).\n";

const std::vector<Method>& demo_methods() {
  static const std::vector<Method> methods = {Method::kDsd, Method::kPose, Method::kStatic};
  return methods;
}

int run_demo(const DemoOptions& options) {
  if (mkdir(options.directory.c_str(), 0755) != 0 && errno != EEXIST) {
    std::fprintf(stderr, "poselod: error: cannot create '%s' (%s)\n", options.directory.c_str(), std::strerror(errno));
    return 1;
  }
  const std::string dir = options.directory + "/";
  FigureOptions figure;
  figure.resolution = 96;
  const ProceduralRig rig = make_figure(figure);
  std::string error;
  if (!write_rig_gltf(rig, dir + "figure.glb", &error)) {
    std::fprintf(stderr, "poselod: error: %s\n", error.c_str());
    return 1;
  }
  if (!options.quiet)
    std::fprintf(stderr, "poselod: wrote %sfigure.glb (%zu triangles, %zu joints, %zu clips)\n", dir.c_str(),
                 rig.mesh.triangle_count(), rig.skeleton.nodes.size(), rig.clips.size());
  for (Method method : demo_methods()) {
    BakeOptions bake;
    bake.input = dir + "figure.glb";
    bake.output = dir + "figure_" + to_string(method) + ".glb";
    bake.report = dir + "figure_" + to_string(method) + ".report.json";
    bake.ratio = 0.1;
    bake.method = method;
    bake.quiet = options.quiet;
    if (const int r = run_bake(bake); r != 0) return r;
  }
  {
    // The progressive products: a glTF LOD chain (MSFT_lod) and the streaming file.
    BakeOptions bake;
    bake.input = dir + "figure.glb";
    bake.output = dir + "figure_lods.glb";
    bake.report = dir + "figure_lods.report.json";
    bake.stream = dir + "figure.plod";
    bake.lods = {0.5, 0.25, 0.1, 0.03};
    bake.quiet = options.quiet;
    if (const int r = run_bake(bake); r != 0) return r;
  }

  // Pictures of the original and the bakes side by side, in the bind pose and bent (the crouch,
  // which the bake's table poses cover but which is not one of them, and a walk), and the
  // pose-aware error of each bake.
  PreviewRequest preview;
  preview.files = {dir + "figure.glb"};
  preview.labels = {"original"};
  for (Method method : demo_methods()) {
    preview.files.push_back(dir + "figure_" + to_string(method) + ".glb");
    preview.labels.push_back(std::string(to_string(method)) +
                             (method == BakeOptions().method ? " (default)" : method == Method::kStatic ? " (bind pose)" : ""));
  }
  preview.poses = {"bind", "Crouch@1.0", "Walk@0.25"};
  preview.width = 260;
  preview.height = 380;
  preview.error_max_relative = 0.005;
  for (const char* color : {"flat", "random", "area", "error"}) {
    preview.color = color;
    preview.output = dir + "figure_" + color + ".png";
    preview.title = std::string("poselod demo at 10% of the triangles, ") + color + " colouring";
    if (!run_preview(preview, &error)) {
      std::fprintf(stderr, "poselod: error: %s\n", error.c_str());
      return 1;
    }
  }
  const int file_count = int(preview.files.size());
  std::vector<tinygltf::Model> models(preview.files.size());
  std::vector<ImportedScene> scenes(preview.files.size());
  std::vector<std::string> warnings;
  for (int i = 0; i < file_count; ++i)
    if (!load_gltf(preview.files[size_t(i)], &models[size_t(i)], &error, &warnings) ||
        !import_scene(models[size_t(i)], &scenes[size_t(i)], &error)) {
      std::fprintf(stderr, "poselod: error: %s\n", error.c_str());
      return 1;
    }
  TestPoseOptions tpo;
  tpo.frames_per_clip = 8;
  tpo.sampled = 16;
  std::vector<TestPose> poses;
  PoseAwareMetro metro;
  if (!make_test_poses(scenes[0], tpo, &poses, &error) || !metro.init(scenes[0], poses, MetroOptions(), &error)) {
    std::fprintf(stderr, "poselod: error: %s\n", error.c_str());
    return 1;
  }
  std::string summary = "pose-aware error over " + std::to_string(poses.size()) +
                        " poses (bind, 8 frames of each clip, 16 sampled), % of the bind-pose diagonal:\n";
  for (int i = 1; i < file_count; ++i) {
    Measurement m;
    if (!metro.measure(scenes[size_t(i)], &m, &error)) {
      std::fprintf(stderr, "poselod: error: %s\n", error.c_str());
      return 1;
    }
    char line[256];
    std::snprintf(line, sizeof(line), "  %-20s hausdorff mean %.3f  max %.3f  p95 %.3f  rms mean %.4f\n",
                  preview.labels[size_t(i)].c_str(), 100 * m.hausdorff_mean / m.diagonal, 100 * m.hausdorff_max / m.diagonal,
                  100 * m.hausdorff_p95 / m.diagonal, 100 * m.rms_mean / m.diagonal);
    summary += line;
  }
  if (!write_file_atomic(dir + "figure_measure.txt", summary, &error)) {
    std::fprintf(stderr, "poselod: error: %s\n", error.c_str());
    return 1;
  }
  if (!options.quiet) std::fprintf(stderr, "poselod: %s", summary.c_str());
  if (!options.quiet)
    std::fprintf(stderr, "poselod: wrote %sfigure_{flat,random,area,error}.png and %sfigure_measure.txt\n", dir.c_str(), dir.c_str());
  return 0;
}

}  // namespace poselod
