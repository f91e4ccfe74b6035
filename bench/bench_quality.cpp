// SPDX-License-Identifier: MIT
// The quality table: every method at 10%, 3% and 1% of the triangles, on the procedural leg
// and figure and on every model in ../shared/models, measured with the pose-aware Metro on
// motion the bake did not see, against meshoptimizer at the same triangle count. Writes a
// Markdown report with tables and preview pictures of the worst pose. Then the multi-part
// characters: the figure and Xbot's body cut into one mesh per dominant joint
// (split_mesh_by_joint), baked under one error budget for the whole file (the default), with
// --per-mesh, and with the baselines, each row with the spread of the meshes' own errors.
//
//   bench_quality [--models DIR] [--out FILE.md] [--pictures DIR] [--work DIR] [--samples N]
//                 [--only NAME,NAME] [--ratios 0.1,0.03,0.01] [--methods SPEC,...]
//                 [--multipart-methods SPEC,...] [--picture-methods SPEC,...]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bake/bake_command.h"
#include "bake/character_budget.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_io.h"
#include "measure/pose_aware_metro.h"
#include "measure/test_poses.h"
#include "meshopt_baseline.h"
#include "preview/preview_command.h"
#include "quality_cases.h"
#include "quality_report.h"

using namespace poselod;
using namespace poselod::quality;

namespace {

struct Options {
  std::string models_dir = "../shared/models", out_md = "bench/RESULTS.md", pictures = "bench/results",
              work = "build/bench_quality", only;
  std::vector<double> ratios = {0.1, 0.03, 0.01};
  size_t samples = 10000;
  std::string method_specs =
      "pose optimal,pose subset,pose+fold0 optimal,dsd optimal,dsd subset,static optimal,static subset,"
      "static+fold0 optimal,static+fold0+reg0.1 optimal";
  std::string picture_methods = "pose optimal,dsd optimal,static+fold0 optimal,static+fold0+reg0.1 optimal";
  // The characters in pieces: the bake's default (one budget, dsd), the same per mesh, and the
  // regularized bind-pose baseline (static+reg), besides meshoptimizer; all are pictured.
  // `dsd optimal uncut` is the reference: the character before the cut, no borders to lock.
  std::string multipart_specs = "dsd optimal,dsd optimal per-mesh,static+fold0+reg0.1 optimal,dsd optimal uncut";
};

Options parse_args(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--models") o.models_dir = v;
    else if (a == "--out") o.out_md = v;
    else if (a == "--pictures") o.pictures = v;
    else if (a == "--work") o.work = v;
    else if (a == "--samples") o.samples = size_t(std::atol(v.c_str()));
    else if (a == "--only") o.only = v;
    else if (a == "--methods") o.method_specs = v;
    else if (a == "--picture-methods") o.picture_methods = v;
    else if (a == "--multipart-methods") o.multipart_specs = v;
    else if (a == "--ratios") {
      o.ratios.clear();
      for (const std::string& r : split(v, ',')) o.ratios.push_back(std::atof(r.c_str()));
    }
  }
  return o;
}

bool load(const std::string& path, tinygltf::Model* model, ImportedScene* scene, std::string* error) {
  std::vector<std::string> warnings;
  return load_gltf(path, model, error, &warnings) && import_scene(*model, scene, error);
}

size_t triangles_of(const ImportedScene& s) { return s.triangle_count(); }

// Each mesh's error from a bake report (world units, `scene` is the bake's input), their max and
// median; the vertices on shared borders. The pieces of a joined mesh (the character budget joins
// pieces that meet, tools/bake/join_pieces.h) each count with that mesh's error.
bool read_spread(const std::string& report, const ImportedScene& scene, Row* row, std::string* error) {
  std::ifstream in(report);
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  size_t meshes = 0;
  if (!j.is_discarded() && j.contains("meshes") && j["meshes"].is_array())
    for (const nlohmann::json& m : j["meshes"]) meshes += m.contains("pieces") ? m["pieces"].size() : 1;
  if (meshes != scene.meshes.size()) {
    *error = report + ": not a bake report of this file";
    return false;
  }
  const bool character = j["budget"].value("mode", "") == "character";
  std::vector<double> errors;
  for (size_t i = 0; i < j["meshes"].size(); ++i) {
    const nlohmann::json& m = j["meshes"][i];
    const double e = character ? m.value("error", 0.0) : m.value("max_error", 0.0) * mesh_error_scale(scene, i);
    errors.insert(errors.end(), m.contains("pieces") ? m["pieces"].size() : 1, e);
    row->shared_border_vertices += m.value("shared_border_vertices", size_t(0));
    row->vertices += m["vertices"].value("before", size_t(0));
  }
  std::sort(errors.begin(), errors.end());
  const size_t n = errors.size();
  row->has_spread = n > 0;
  row->mesh_error_max = n ? errors.back() : 0;
  row->mesh_error_median = n == 0 ? 0 : n % 2 ? errors[n / 2] : 0.5 * (errors[n / 2 - 1] + errors[n / 2]);
  return true;
}

// A case's reference, its test poses and the Metro that measures against them.
struct Reference {
  tinygltf::Model model;
  ImportedScene scene;
  PoseConfig config;
  std::vector<TestPose> poses;
  PoseAwareMetro metro;
};

bool load_reference(const ModelCase& mc, size_t samples, Reference* ref, std::string* error) {
  if (!load(mc.path, &ref->model, &ref->scene, error)) {
    std::fprintf(stderr, "%s: %s\n", mc.path.c_str(), error->c_str());
    return false;
  }
  TestPoseOptions tpo = mc.test;
  tpo.seed = 7;
  if (!mc.pose_config.empty()) {
    if (!load_pose_config(mc.pose_config, &ref->config, error)) return false;
    tpo.config = &ref->config;
  }
  if (!make_test_poses(ref->scene, tpo, &ref->poses, error)) {
    std::fprintf(stderr, "%s: %s\n", mc.name.c_str(), error->c_str());
    return false;
  }
  MetroOptions mo;
  mo.samples = samples;
  mo.seed = 7;
  if (!ref->metro.init(ref->scene, ref->poses, mo, error)) {
    std::fprintf(stderr, "%s: %s\n", mc.name.c_str(), error->c_str());
    return false;
  }
  return true;
}

// Bakes `mc` with the poselod method `method` to `row->file`; for a multi-part case, reads each
// mesh's error from the bake report.
bool bake_poselod(const ModelCase& mc, const MethodCase& method, const ImportedScene& ref, Row* row,
                  std::string* error) {
  BakeOptions bo;
  bo.input = method.uncut && !mc.uncut_path.empty() ? mc.uncut_path : mc.path;
  bo.output = row->file;
  bo.ratio = row->ratio;
  bo.method = method.method;
  bo.placement = method.placement;
  bo.regularize = method.regularize;
  if (method.pose_norm > 0) bo.pose_norm = method.pose_norm;
  bo.fold_weight = method.fold;
  bo.poses.bind_weight = method.bind_weight;
  if (method.poses > 0) bo.poses.pose_count = method.poses;
  if (method.seed > 0) bo.poses.seed = method.seed;
  bo.poses.clips = mc.clips;
  bo.poses.source = mc.pose_source;
  bo.pose_config = mc.pose_config;
  bo.per_mesh = method.per_mesh;
  bo.max_error = HUGE_VAL;  // no error ceiling: every method compared at the same triangle count
  bo.quiet = true;
  const bool spread = mc.multipart && !method.uncut;  // the report's meshes are the pieces
  bo.report = row->file.substr(0, row->file.size() - 4) + ".json";
  if (run_bake(bo) != 0) return false;
  {
    // What the bake says about a target it did not reach ("... stopped at N triangles ...").
    std::ifstream in(bo.report);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (!j.is_discarded() && j.contains("warnings") && j["warnings"].is_array())
      for (const nlohmann::json& w : j["warnings"])
        if (w.is_string() && w.get<std::string>().find("stopped at") != std::string::npos)
          row->short_reason += (row->short_reason.empty() ? "" : "; ") + w.get<std::string>();
  }
  if (spread && !read_spread(bo.report, ref, row, error)) {
    std::fprintf(stderr, "%s\n", error->c_str());
    return false;
  }
  return true;
}

// Simplifies `mc` with `method` to `ratio` of its triangles, timed, and measures the result.
bool bake_and_measure(const ModelCase& mc, const MethodCase& method, double ratio, const std::string& work,
                      const Reference& ref, Row* row, std::string* error) {
  row->method = method.label;
  row->ratio = ratio;
  row->target = size_t(std::llround(ratio * double(triangles_of(ref.scene))));
  std::string tag = method.label;
  std::replace(tag.begin(), tag.end(), ' ', '_');
  std::replace(tag.begin(), tag.end(), '+', 'p');
  row->file = work + "/" + mc.name + "_" + fmt(ratio, "%.2f") + "_" + tag + ".glb";
  const auto t0 = std::chrono::steady_clock::now();
  if (method.meshopt) {
    std::vector<SkinnedMesh> simplified;
    tinygltf::Model out;
    std::vector<std::string> warnings;
    meshopt_simplify_scene(ref.scene, ratio, &simplified);
    if (!export_scene(ref.model, ref.scene, simplified, &out, error, &warnings) || !save_gltf(out, row->file, error)) {
      std::fprintf(stderr, "%s meshopt: %s\n", mc.name.c_str(), error->c_str());
      return false;
    }
  } else if (!bake_poselod(mc, method, ref.scene, row, error)) {
    return false;
  }
  row->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  tinygltf::Model cand_model;
  ImportedScene cand;
  if (!load(row->file, &cand_model, &cand, error) || !ref.metro.measure(cand, &row->m, error)) {
    std::fprintf(stderr, "%s %s: %s\n", mc.name.c_str(), method.label.c_str(), error->c_str());
    return false;
  }
  row->triangles = triangles_of(cand);
  return true;
}

// Pictures at the middle ratio: the first method's worst test pose, coloured by error, beside the
// original, the pictured methods and meshoptimizer. Returns the picture's ratio and that pose.
void draw_pictures(const ModelCase& mc, const std::vector<MethodCase>& methods, const Options& opt,
                   const CaseRows& case_rows, const Reference& ref, double* pic_ratio, std::string* worst,
                   std::string* error) {
  *pic_ratio = opt.ratios.size() > 1 ? opt.ratios[1] : opt.ratios[0];
  const RatioRows& rows = case_rows.at(*pic_ratio);
  const Row& pose_row = rows.at(methods.front().label);
  *worst = pose_row.m.poses[pose_row.m.worst_pose].label;
  PreviewRequest pr;
  pr.files = {mc.path};
  pr.labels = {"original"};
  std::vector<std::string> pictured = split(opt.picture_methods, ',');
  if (mc.multipart) {
    pictured.clear();
    for (const MethodCase& m : methods)
      if (!m.meshopt) pictured.push_back(m.label);
  }
  for (const std::string& pm : pictured) {
    if (!rows.count(pm)) continue;
    pr.files.push_back(rows.at(pm).file);
    pr.labels.push_back(pm);
  }
  pr.files.push_back(rows.at(methods.back().label).file);
  pr.labels.push_back("meshoptimizer");
  pr.poses = {"bind"};
  pr.extra_poses = {ref.metro.poses()[pose_row.m.worst_pose]};
  pr.width = 240;
  pr.height = mc.name == "FoxClassic" ? 200 : 340;
  pr.azimuth = mc.name == "FoxClassic" ? 70.0f : 25.0f;
  for (const char* color : {"error"}) {
    pr.color = color;
    pr.output = opt.pictures + "/" + mc.name + "_" + color + ".png";
    pr.title = mc.name + " at " + fmt(100 * *pic_ratio, "%.0f") + "%, " + color + " colouring";
    if (!run_preview(pr, error)) std::fprintf(stderr, "preview %s: %s\n", mc.name.c_str(), error->c_str());
  }
}

// One case: every method at every ratio, measured into `case_rows`, its section written to `sec`.
bool run_case(const ModelCase& mc, const std::vector<MethodCase>& methods, const Options& opt, std::ostream& sec,
              CaseRows* case_rows, std::string* error) {
  std::fprintf(stderr, "== %s\n", mc.name.c_str());
  Reference ref;
  if (!load_reference(mc, opt.samples, &ref, error)) return false;
  const size_t ref_tris = triangles_of(ref.scene);
  write_case_heading(sec, mc, ref_tris, ref.scene.meshes.size(), ref.poses.size());
  for (double ratio : opt.ratios) {
    write_ratio_heading(sec, mc.multipart, ratio, ref_tris);
    RatioRows& rows = (*case_rows)[ratio];
    for (const MethodCase& method : methods) {
      Row row;
      if (!bake_and_measure(mc, method, ratio, opt.work, ref, &row, error)) return false;
      rows[method.label] = row;
      std::fprintf(stderr, "  %5.2f %-22s %6zu tris  hausdorff mean %.3f%% max %.3f%%  rms %.4f%%\n", ratio,
                   method.label.c_str(), row.triangles, 100 * row.m.hausdorff_mean / row.m.diagonal,
                   100 * row.m.hausdorff_max / row.m.diagonal, 100 * row.m.rms_mean / row.m.diagonal);
    }
    write_ratio_table(sec, mc.multipart, methods, rows);
  }
  if (mc.multipart) write_border_notes(sec, *case_rows, opt.ratios);
  double pic_ratio = 0;
  std::string worst;
  draw_pictures(mc, methods, opt, *case_rows, ref, &pic_ratio, &worst, error);
  write_picture(sec, mc.name, methods.front().label, pic_ratio, worst);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse_args(argc, argv);
  std::system(("mkdir -p '" + opt.work + "' '" + opt.pictures + "'").c_str());
  const auto t_start = std::chrono::steady_clock::now();
  std::string error;

  std::vector<ModelCase> cases;
  std::string multipart_notes;
  if (!list_cases(opt.work, opt.models_dir, opt.only, &cases, &multipart_notes, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  bool methods_ok = true, multipart_ok = true;
  const std::vector<MethodCase> methods = parse_methods(opt.method_specs, &methods_ok);
  const std::vector<MethodCase> multipart_methods = parse_methods(opt.multipart_specs, &multipart_ok);
  if (!methods_ok || !multipart_ok) return 2;

  std::ostringstream md, mp;  // mp: the multi-part section, after the single-part summaries
  write_intro(md, cpu_name(), opt.samples);
  Results all, all_multipart;
  double multipart_seconds = 0;
  for (const ModelCase& mc : cases) {
    if (!wanted(opt.only, mc.name)) continue;
    const auto case_start = std::chrono::steady_clock::now();
    CaseRows& case_rows = (mc.multipart ? all_multipart : all)[mc.name];
    if (!run_case(mc, mc.multipart ? multipart_methods : methods, opt, mc.multipart ? mp : md, &case_rows, &error))
      return 1;
    if (mc.multipart)
      multipart_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - case_start).count();
  }

  write_summaries(md, all, methods, opt.ratios);
  if (!all_multipart.empty() || !multipart_notes.empty())
    write_multipart_section(md, all_multipart, multipart_notes, mp.str(), multipart_methods, opt.ratios,
                            multipart_seconds);
  write_target_check(md, all, all_multipart, "dsd optimal", opt.ratios);
  const double minutes = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count() / 60.0;
  write_run_line(md, argc, argv, minutes);
  write_report_file(opt.out_md, md.str());
  std::fprintf(stderr, "wrote %s (%.1f min)\n", opt.out_md.c_str(), minutes);
  return 0;
}
