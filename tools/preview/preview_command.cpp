// SPDX-License-Identifier: MIT
#include "preview_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cli/command_line.h"
#include "gltf/gltf_io.h"
#include "measure/pose_aware_metro.h"
#include "measure/retarget.h"
#include "measure/triangle_area.h"
#include "measure/test_poses.h"
#include "face_colors.h"
#include "png_file.h"
#include "raycast_renderer.h"

namespace poselod {
namespace {

const char* kUsage = "usage: poselod preview IN.glb OUT.png [options]\n";

struct Loaded {
  tinygltf::Model model;
  ImportedScene scene;
};

bool load(const std::string& path, Loaded* out, std::string* error) {
  std::vector<std::string> warnings;
  if (!load_gltf(path, &out->model, error, &warnings)) return false;
  if (!import_scene(out->model, &out->scene, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

bool parse_time(const std::string& spec, std::string* name, double* time) {
  const size_t at = spec.rfind('@');
  if (at == std::string::npos) return false;
  *name = spec.substr(0, at);
  return parse_double(spec.substr(at + 1), time);
}

bool pose_from_spec(const std::string& spec, const ImportedScene& ref, uint64_t seed, std::vector<Loaded>* anim_files,
                    TestPose* out, std::string* error) {
  if (spec == "bind") {
    out->label = "bind";
    out->bind = true;
    return true;
  }
  if (spec.rfind("sampled:", 0) == 0) {
    size_t n = 0;
    if (!parse_size(spec.substr(8), &n)) {
      *error = "--pose " + spec + ": expected sampled:N";
      return false;
    }
    TestPoseOptions o;
    o.bind = false;
    o.clips = "none";
    o.sampled = n + 1;
    o.seed = seed;
    std::vector<TestPose> poses;
    if (!make_test_poses(ref, o, &poses, error)) return false;
    *out = poses.back();
    return true;
  }
  if (spec.rfind("anim:", 0) == 0) {
    const std::string rest = spec.substr(5);
    const size_t colon = rest.rfind(':');
    std::string clip_name;
    double time = 0;
    if (colon == std::string::npos || !parse_time(rest.substr(colon + 1), &clip_name, &time)) {
      *error = "--pose " + spec + ": expected anim:FILE:CLIP@TIME";
      return false;
    }
    anim_files->emplace_back();
    Loaded& source = anim_files->back();
    if (!load(rest.substr(0, colon), &source, error)) return false;
    std::vector<const AnimationClip*> clips;
    if (!select_clips(source.scene.clips, clip_name, &clips, error)) return false;
    Retargeter r;
    if (!r.init(source.scene, ref, error)) return false;
    *out = r.pose(*clips[0], time);
    return true;
  }
  std::string clip_name;
  double time = 0;
  if (!parse_time(spec, &clip_name, &time)) {
    *error = "--pose " + spec + ": expected bind, CLIP@TIME, sampled:N or anim:FILE:CLIP@TIME";
    return false;
  }
  std::vector<const AnimationClip*> clips;
  if (!select_clips(ref.clips, clip_name, &clips, error)) return false;
  *out = clip_pose(ref, *clips[0], time);
  return true;
}

double median_area(const PosedGeometry& g) {
  std::vector<double> a(g.triangle_count());
  for (size_t t = 0; t < a.size(); ++t) {
    const float* p[3];
    for (int k = 0; k < 3; ++k) p[k] = &g.positions[size_t(g.indices[t * 3 + size_t(k)]) * 3];
    a[t] = triangle_area(p[0], p[1], p[2]);
  }
  if (a.empty()) return 1;
  std::nth_element(a.begin(), a.begin() + long(a.size() / 2), a.end());
  return std::max(a[a.size() / 2], 1e-30);
}

std::string base_name(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

bool run_preview(const PreviewRequest& request, std::string* error) {
  if (request.files.empty()) {
    *error = "no input file";
    return false;
  }
  // The picture's name and folder, before anything is loaded: not one of the files read (those
  // shown and those of anim: poses).
  std::vector<std::string> inputs = request.files;
  for (const std::string& spec : request.poses)
    if (spec.rfind("anim:", 0) == 0 && spec.rfind(':') > 5) inputs.push_back(spec.substr(5, spec.rfind(':') - 5));
  if (!check_outputs("preview", inputs, {{request.output, "", {".png"}}}, error)) return false;
  std::vector<Loaded> files(request.files.size());
  for (size_t i = 0; i < files.size(); ++i)
    if (!load(request.files[i], &files[i], error)) return false;
  const ImportedScene& ref = files[0].scene;
  std::vector<Loaded> anim_files;
  anim_files.reserve(request.poses.size());
  std::vector<TestPose> poses;
  for (const std::string& spec : request.poses) {
    TestPose p;
    if (!pose_from_spec(spec, ref, request.seed, &anim_files, &p, error)) return false;
    poses.push_back(std::move(p));
  }
  poses.insert(poses.end(), request.extra_poses.begin(), request.extra_poses.end());
  if (poses.empty()) {
    *error = "no poses to show";
    return false;
  }
  bool moving = false;
  for (const TestPose& p : poses) moving |= !p.bind;
  for (size_t f = 1; moving && f < files.size() && joint_count(ref) > 0; ++f) {
    const size_t joints = joint_count(files[f].scene), matched = matched_joints(ref, files[f].scene);
    if (joints == 0)
      std::fprintf(stderr, "poselod: warning: %s has no skin: the poses of %s do not move it\n", request.files[f].c_str(),
                   request.files[0].c_str());
    else if (matched < joints)
      std::fprintf(stderr, "poselod: warning: only %zu of the %zu joints of %s match a joint of %s by name; the others "
                   "keep their rest transforms in the posed rows\n", matched, joints, request.files[f].c_str(),
                   request.files[0].c_str());
  }
  float lo[3], hi[3];
  const double diag = bind_bounds(ref, lo, hi);
  PoseAwareMetro metro;
  if (request.color == "error") {
    MetroOptions mo;
    mo.samples = 1;
    if (!metro.init(ref, poses, mo, error)) return false;
  }
  TestPose bind;
  bind.bind = true;
  const double reference_area = median_area(pose_scene(ref, bind));
  const double error_max = request.error_max > 0 ? request.error_max : request.error_max_relative * diag;

  std::vector<PreviewPanel> panels;
  for (size_t p = 0; p < poses.size(); ++p) {
    for (size_t f = 0; f < files.size(); ++f) {
      PreviewPanel panel;
      const PosedGeometry g = pose_scene(files[f].scene, poses[p]);
      panel.positions = g.positions;
      panel.indices = g.indices;
      const size_t nt = g.triangle_count();
      if (request.color == "area") {
        const PosedGeometry b = pose_scene(files[f].scene, bind);
        panel.face_colors = area_colors(b.positions, b.indices, reference_area);
      } else if (request.color == "random") {
        panel.face_colors = random_colors(nt, 1);
      } else if (request.color == "error") {
        panel.face_colors = heat_colors(metro.face_errors(g, p), error_max);
      } else {
        panel.face_colors = flat_colors(nt);
      }
      const std::string label = f < request.labels.size() ? request.labels[f] : base_name(request.files[f]);
      panel.caption = label + "\n" + std::to_string(nt) + " triangles\n" + poses[p].label;
      for (int k = 0; k < 3; ++k) {
        panel.frame_min[k] = lo[k];
        panel.frame_max[k] = hi[k];
      }
      panel.edges = request.edges;
      panels.push_back(std::move(panel));
    }
  }
  RenderOptions ro;
  ro.panel_width = request.width;
  ro.panel_height = request.height;
  ro.columns = int(files.size());
  ro.azimuth_degrees = request.azimuth;
  ro.elevation_degrees = request.elevation;
  ro.title = request.title;
  Image image;
  if (!render_panels(panels, ro, &image, error)) return false;
  return write_png(image, request.output, error);
}

int preview_main(const std::vector<std::string>& args) {
  PreviewRequest r;
  r.poses.clear();
  std::vector<std::string> positional, compared;
  CommandLine cli("preview", kUsage);
  cli.positionals(&positional);
  // Every argument after --compare up to the next option (none is fine).
  cli.app()
      .add_option("--compare", compared, "more files side by side (IN is the reference)")
      ->type_name("A.glb [B.glb ...]")
      ->expected(0, CLI::detail::expected_max_vector_size)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cli.each("--label", &r.labels, "NAME", "column label, once per file in order  [file names]", text("needs a name"));
  cli.each("--pose", &r.poses, "SPEC", "a row per pose: bind | CLIP@TIME | sampled:N | anim:FILE:CLIP@TIME  [bind]",
           text("needs a pose"));
  const char* colors = "must be flat, area, random or error";
  cli.value("--color", &r.color, "flat|area|random|error",
            "face colouring: flat shaded; log face area (red = most simplified); random per face; distance to IN in "
            "that pose",
            choice({{"flat", "flat"}, {"area", "area"}, {"random", "random"}, {"error", "error"}}, colors, colors, false));
  cli.value("--error-max", &r.error_max, "E", "distance shown as full red (model units)",
            number([](double e) { return e > 0; }, "needs a positive number"))
      ->default_str("2% of the diagonal");
  cli.flag("--edges", &r.edges, "draw triangle edges");
  cli.value("--size",
            [&r](const std::string& v) { std::sscanf(v.c_str(), "%dx%d", &r.width, &r.height); }, "WxH",
            "panel size in pixels",
            custom(
                [](std::string& v) {
                  int w = 0, h = 0;
                  return std::sscanf(v.c_str(), "%dx%d", &w, &h) == 2 && w >= 16 && h >= 16 && w <= 8192 && h <= 8192;
                },
                "needs WxH between 16 and 8192"))
      ->default_str(std::to_string(r.width) + "x" + std::to_string(r.height));
  const Rule degrees = number([](double) { return true; }, "needs degrees");
  cli.value("--azimuth", &r.azimuth, "DEG", "camera direction around the vertical axis (0 = front)", degrees);
  cli.value("--elevation", &r.elevation, "DEG", "camera elevation", degrees);
  cli.value("--title", &r.title, "TEXT", "a line above the picture", text("needs text"));
  cli.value("--seed", &r.seed, "S", "seed for sampled:N poses", integer(0, SIZE_MAX, "needs a non-negative integer"));
  const int parsed = cli.parse(args);
  if (parsed != 0) return parsed == kHelpShown ? 0 : parsed;
  for (const std::string& file : compared)
    if (!file.empty()) r.files.push_back(file);
  if (positional.size() != 2) return cli.usage_error("preview needs IN.glb and OUT.png");
  r.files.insert(r.files.begin(), positional[0]);
  r.output = positional[1];
  if (r.poses.empty()) r.poses.push_back("bind");
  std::string error;
  if (!run_preview(r, &error)) {
    std::fprintf(stderr, "poselod: error: %s\n", error.c_str());
    return 1;
  }
  return 0;
}

}  // namespace poselod
