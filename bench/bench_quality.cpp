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
//                 [--multipart-methods SPEC,...]
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/stat.h>
#include <thread>

#include "bake/bake_command.h"
#include "bake/character_budget.h"
#include "gltf/gltf_export.h"
#include "gltf/gltf_io.h"
#include "measure/pose_aware_metro.h"
#include "measure/test_poses.h"
#include "meshopt_baseline.h"
#include "preview/preview_command.h"
#include "procedural/piece_split.h"
#include "procedural/procedural_gltf.h"

using namespace poselod;

// RESULTS.md from this line on is the performance section, written by hand from bench_scale and
// bench_playback; a new quality run keeps it.
constexpr const char* kPerformanceMarker = "<!-- performance: kept by bench_quality -->";

namespace {

struct ModelCase {
  std::string name, path;
  std::string clips = "all", pose_source = "auto", pose_config;  // what the bake sees
  TestPoseOptions test;                                           // what the measure sees
  std::string held_out;                                           // prose for the report
  bool multipart = false;  // a character in pieces: the multi-part methods and section
  size_t pieces = 0;       // how many meshes the cut made
  std::string cut;         // prose: what was cut, and how
  std::string uncut_path;  // the character before the cut
};

struct MethodCase {
  std::string label;
  bool meshopt = false;
  Method method = Method::kPose;
  Placement placement = Placement::kOptimal;
  float regularize = 0;
  float fold = 1;  // the bake's default
  double bind_weight = 0;
  bool per_mesh = false;  // BakeOptions::per_mesh: each mesh to its own ratio, no shared budget
  bool uncut = false;     // multi-part cases: bake the uncut character, measure against the pieces
};

struct Row {
  std::string method;
  double ratio = 0;
  size_t triangles = 0, target = 0;
  Measurement m;
  std::string file;
  double seconds = 0;
  // poselod rows (from the bake report), in world units: each mesh's error ("error" under the
  // character's budget, "max_error" times the mesh's error scale with --per-mesh), its max and
  // median over the meshes; the vertices on borders shared with other meshes (locked).
  bool has_spread = false;
  double mesh_error_max = 0, mesh_error_median = 0;
  size_t shared_border_vertices = 0, vertices = 0;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string x; std::getline(ss, x, sep);)
    if (!x.empty()) out.push_back(x);
  return out;
}

// "pose optimal", "static+reg0.1 subset", "dsd optimal"; "+reg" alone means weight 0.1; a third
// word "per-mesh" bakes each mesh on its own ("dsd optimal per-mesh"), "uncut" bakes a multi-part
// case's character before the cut.
bool parse_method(const std::string& spec, MethodCase* out) {
  std::stringstream ss(spec);
  std::string name, placement, budget, rest;
  ss >> name >> placement >> budget >> rest;
  if (!rest.empty() || (!budget.empty() && budget != "per-mesh" && budget != "uncut")) return false;
  MethodCase m;
  m.label = spec;
  // Modifiers: +regW (regularization weight, default 0.1), +foldW (fold weight; the bake's
  // default of 1 when not given, +fold0 for plain QSlim planes), +bindW (weight of the bind pose
  // in the pose integral, default 0.25).
  std::vector<std::string> parts = split(name, '+');
  const std::string base = parts.empty() ? name : parts[0];
  for (size_t i = 1; i < parts.size(); ++i) {
    if (parts[i].rfind("reg", 0) == 0) m.regularize = parts[i].size() > 3 ? std::stof(parts[i].substr(3)) : 0.1f;
    else if (parts[i].rfind("fold", 0) == 0) m.fold = parts[i].size() > 4 ? std::stof(parts[i].substr(4)) : 1.0f;
    else if (parts[i].rfind("bind", 0) == 0) m.bind_weight = parts[i].size() > 4 ? std::stod(parts[i].substr(4)) : 0.25;
    else return false;
  }
  if (base == "pose") m.method = Method::kPose;
  else if (base == "static") m.method = Method::kStatic;
  else if (base == "dsd") m.method = Method::kDsd;
  else return false;
  if (placement == "optimal" || placement.empty()) m.placement = Placement::kOptimal;
  else if (placement == "subset") m.placement = Placement::kSubset;
  else return false;
  m.per_mesh = budget == "per-mesh";
  m.uncut = budget == "uncut";
  *out = m;
  return true;
}

std::vector<MethodCase> parse_methods(const std::string& specs, bool* ok) {
  std::vector<MethodCase> methods;
  *ok = true;
  for (const std::string& spec : split(specs, ',')) {
    MethodCase m;
    if (!parse_method(spec, &m)) {
      std::fprintf(stderr,
                   "bad method '%s' (expected e.g. 'pose optimal', 'static+reg0.1 subset', 'dsd optimal per-mesh')\n",
                   spec.c_str());
      *ok = false;
    }
    methods.push_back(m);
  }
  methods.push_back({"meshoptimizer " + meshopt_version(), true});
  return methods;
}

bool file_exists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0;
}


bool load(const std::string& path, tinygltf::Model* model, ImportedScene* scene, std::string* error) {
  std::vector<std::string> warnings;
  return load_gltf(path, model, error, &warnings) && import_scene(*model, scene, error);
}

size_t triangles_of(const ImportedScene& s) { return s.triangle_count(); }

// Cuts the mesh named `mesh` (or the first mesh, when empty) of `in` into one mesh per dominant
// joint (split_mesh_by_joint) and writes the result to `out`.
bool write_pieces(const std::string& in, const std::string& mesh, size_t min_triangles, const std::string& out,
                  size_t* pieces, std::string* error) {
  tinygltf::Model m;
  std::vector<std::string> warnings;
  if (!load_gltf(in, &m, error, &warnings)) return false;
  int node = -1;
  for (size_t n = 0; n < m.nodes.size() && node < 0; ++n) {
    const int k = m.nodes[n].mesh;
    if (k >= 0 && (mesh.empty() || m.meshes[size_t(k)].name == mesh)) node = int(n);
  }
  if (node < 0) {
    *error = in + ": no node draws mesh '" + mesh + "'";
    return false;
  }
  return split_mesh_by_joint(&m, node, min_triangles, pieces, error) && save_gltf(m, out, error);
}

// Each mesh's error from a bake report (world units, `scene` is the bake's input), their max and
// median; the vertices on shared borders.
bool read_spread(const std::string& report, const ImportedScene& scene, Row* row, std::string* error) {
  std::ifstream in(report);
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("meshes") || !j["meshes"].is_array() ||
      j["meshes"].size() != scene.meshes.size()) {
    *error = report + ": not a bake report of this file";
    return false;
  }
  const bool character = j["budget"].value("mode", "") == "character";
  std::vector<double> errors;
  for (size_t i = 0; i < j["meshes"].size(); ++i) {
    const nlohmann::json& m = j["meshes"][i];
    errors.push_back(character ? m.value("error", 0.0) : m.value("max_error", 0.0) * mesh_error_scale(scene, i));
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

std::string pct(double x) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.3f", 100 * x);
  return b;
}

std::string fmt(double x, const char* f = "%.2f") {
  char b[32];
  std::snprintf(b, sizeof(b), f, x);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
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
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--models") models_dir = v;
    else if (a == "--out") out_md = v;
    else if (a == "--pictures") pictures = v;
    else if (a == "--work") work = v;
    else if (a == "--samples") samples = size_t(std::atol(v.c_str()));
    else if (a == "--only") only = v;
    else if (a == "--methods") method_specs = v;
    else if (a == "--picture-methods") picture_methods = v;
    else if (a == "--multipart-methods") multipart_specs = v;
    else if (a == "--ratios") {
      ratios.clear();
      for (const std::string& r : split(v, ',')) ratios.push_back(std::atof(r.c_str()));
    }
  }
  std::system(("mkdir -p '" + work + "' '" + pictures + "'").c_str());
  const auto t_start = std::chrono::steady_clock::now();
  std::string error;

  // Procedural inputs.
  const std::string leg_path = work + "/leg.glb", figure_path = work + "/figure.glb", leg_config = work + "/leg_knee.json";
  {
    LegOptions lo;
    lo.rings = 60;
    lo.segments = 32;
    FigureOptions fo;
    fo.resolution = 96;
    if (!write_rig_gltf(make_leg(lo), leg_path, &error) || !write_rig_gltf(make_figure(fo), figure_path, &error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return 1;
    }
    std::ofstream(leg_config) << R"({"joints": [{"match": "Shin", "flex": [0, 90], "toward": "back"}]})";
  }

  std::vector<ModelCase> cases;
  {
    ModelCase leg;
    leg.name = "leg";
    leg.path = leg_path;
    leg.pose_source = "table";
    leg.pose_config = leg_config;
    leg.test.clips = "all";
    leg.test.sampled = 16;
    leg.held_out = "the Bend clip (knee 0..90..0, 8 frames) and 16 poses sampled with another seed from the same "
                   "0..90 degree knee range; the bake saw its own 32 samples of that range";
    cases.push_back(leg);
    ModelCase fig;
    fig.name = "figure";
    fig.path = figure_path;
    fig.clips = "Walk";
    fig.test.clips = "Crouch";
    fig.test.sampled = 16;
    fig.held_out = "the Crouch clip (not given to the bake, which saw Walk), 16 table poses with another seed";
    cases.push_back(fig);
  }
  const std::string soldier = models_dir + "/Soldier.glb";
  if (file_exists(models_dir + "/Soldier.glb")) {
    ModelCase c;
    c.name = "Soldier";
    c.path = soldier;
    c.clips = "Idle,Walk";
    c.test.clips = "Run";
    c.test.sampled = 16;
    c.test.anim_from = {figure_path};
    c.test.anim_clips = "Crouch";
    c.held_out = "its Run clip (the bake saw Idle and Walk), the figure's Crouch retargeted, 16 table poses with "
                 "another seed";
    cases.push_back(c);
  }
  for (const char* name : {"Xbot", "Ely"}) {
    const std::string p = models_dir + "/" + name + ".glb";
    if (!file_exists(p)) continue;
    ModelCase c;
    c.name = name;
    c.path = p;
    c.test.clips = "none";
    c.test.sampled = 16;
    c.test.anim_from = {soldier, figure_path};
    c.test.anim_clips = "Run,Walk,Crouch";
    c.held_out = "Soldier's Run and Walk and the figure's Crouch retargeted by joint name (its own clip is a still "
                 "pose), 16 table poses with another seed";
    if (!file_exists(soldier)) c.test.anim_from = {figure_path};
    cases.push_back(c);
  }
  if (file_exists(models_dir + "/FoxClassic.glb")) {
    ModelCase c;
    c.name = "FoxClassic";
    c.path = models_dir + "/FoxClassic.glb";
    c.clips = "none";
    c.test.clips = "all";
    c.test.sampled = 16;
    c.held_out = "its walk clip (the bake saw none: generic default), 16 generic poses with another seed";
    cases.push_back(c);
  }

  // Multi-part characters: the same characters cut into one mesh per dominant joint, measured on
  // the motion their uncut versions are measured on. Cut only when asked for (or with no --only).
  const auto wanted = [&](const std::string& name) {
    const auto names = split(only, ',');
    return only.empty() || std::find(names.begin(), names.end(), name) != names.end();
  };
  std::string multipart_notes;
  for (const ModelCase& uncut : std::vector<ModelCase>(cases)) {
    const bool figure = uncut.name == "figure";
    if (!figure && uncut.name != "Xbot") continue;
    ModelCase c = uncut;
    c.name = uncut.name + "_pieces";
    if (!wanted(c.name)) continue;
    c.path = work + "/" + c.name + ".glb";
    c.uncut_path = uncut.path;
    c.multipart = true;
    const size_t min_triangles = figure ? 40 : 200;
    const std::string mesh = figure ? "" : "Beta_Surface";
    if (!write_pieces(uncut.path, mesh, min_triangles, c.path, &c.pieces, &error)) {
      std::fprintf(stderr, "%s: %s\n", c.name.c_str(), error.c_str());
      return 1;
    }
    const char* what =
        figure ? "the figure above" : "Xbot's larger skinned mesh `Beta_Surface` (`Beta_Joints` kept whole)";
    c.cut = std::string(what) + " cut with `split_mesh_by_joint` (min_triangles " + std::to_string(min_triangles) +
            ") into " + std::to_string(c.pieces) + " pieces";
    cases.push_back(c);
  }
  if (!file_exists(models_dir + "/Xbot.glb") && wanted("Xbot_pieces")) {
    multipart_notes += "Xbot_pieces skipped: no " + models_dir + "/Xbot.glb.\n\n";
    std::fprintf(stderr, "Xbot_pieces skipped: no %s/Xbot.glb\n", models_dir.c_str());
  }

  bool methods_ok = true, multipart_ok = true;
  const std::vector<MethodCase> single_methods = parse_methods(method_specs, &methods_ok);
  const std::vector<MethodCase> multipart_methods = parse_methods(multipart_specs, &multipart_ok);
  if (!methods_ok || !multipart_ok) return 2;
  const std::vector<MethodCase>& methods = single_methods;  // the single-part tables and summaries

  std::string cpu = "unknown CPU";
  {
    std::ifstream info("/proc/cpuinfo");
    for (std::string line; std::getline(info, line);)
      if (line.rfind("model name", 0) == 0) {
        cpu = line.substr(line.find(':') + 2);
        break;
      }
  }
  std::ostringstream md;
  md << "# Quality: pose-aware error on held-out motion\n\n"
     << "Machine: " << cpu << ", " << std::thread::hardware_concurrency()
     << " hardware threads, Release build. What these numbers led to is written up in the README's Quality "
        "section.\n\n"
     << "Produced by `build/bin/bench_quality` (see the end of this file for the command). Every bake uses 32 poses "
        "and seed 1; the measure uses other motion (listed per model), seed 7 and "
     << samples
     << " area samples per surface and pose. Distances are the two-sided Hausdorff distance (max over area samples "
        "and vertices, both ways) and the RMS distance, per pose, as a percentage of the reference's bind-pose "
        "bounding-box diagonal; `mean`, `max` and `p95` are over the test poses. `x mo` is the ratio to "
        "meshoptimizer at the same target (below 1: better than meshoptimizer).\n\n"
     << "Methods, all in the same engine unless named otherwise: `pose` = pose-independent quadrics (DeCoro & "
        "Rusinkiewicz 2005); `dsd` = per-pose quadrics, each collapse costed at the new vertex skinned into every pose "
        "(Mohr & Gleicher 2003); `static` = bind-pose quadrics; `optimal` / `subset` placement. By default every "
        "method has fold planes (`--fold-weight 1`: constraint planes along folded edges, so thin sheets keep their "
        "rims); `+fold0` is without them, i.e. plain QSlim planes; `+reg0.1` adds meshoptimizer 1.x-style "
        "regularization (a point quadric at each vertex, weight 0.1), so `static+fold0+reg0.1` is the regularized "
        "bind-pose simplifier that meshoptimizer 1.x ships. `meshoptimizer` = Debian's libmeshoptimizer "
        "`meshopt_simplify` on the bind-pose positions, weights carried by the vertex subset.\n\n";

  std::ostringstream mp;  // the multi-part section, after the single-part summaries
  std::map<std::string, std::map<double, std::map<std::string, Row>>> all, all_multipart;
  double multipart_seconds = 0;
  for (const ModelCase& mc : cases) {
    if (!wanted(mc.name)) continue;
    const auto case_start = std::chrono::steady_clock::now();
    std::ostringstream& sec = mc.multipart ? mp : md;
    const std::vector<MethodCase>& case_methods = mc.multipart ? multipart_methods : single_methods;
    std::fprintf(stderr, "== %s\n", mc.name.c_str());
    tinygltf::Model ref_model;
    ImportedScene ref;
    if (!load(mc.path, &ref_model, &ref, &error)) {
      std::fprintf(stderr, "%s: %s\n", mc.path.c_str(), error.c_str());
      return 1;
    }
    TestPoseOptions tpo = mc.test;
    tpo.seed = 7;
    PoseConfig config;
    if (!mc.pose_config.empty()) {
      if (!load_pose_config(mc.pose_config, &config, &error)) return 1;
      tpo.config = &config;
    }
    std::vector<TestPose> poses;
    if (!make_test_poses(ref, tpo, &poses, &error)) {
      std::fprintf(stderr, "%s: %s\n", mc.name.c_str(), error.c_str());
      return 1;
    }
    PoseAwareMetro metro;
    MetroOptions mo;
    mo.samples = samples;
    mo.seed = 7;
    if (!metro.init(ref, poses, mo, &error)) {
      std::fprintf(stderr, "%s: %s\n", mc.name.c_str(), error.c_str());
      return 1;
    }
    const size_t ref_tris = triangles_of(ref);
    sec << (mc.multipart ? "### " : "## ") << mc.name << "\n\n";
    if (mc.multipart) sec << mc.cut << ": ";
    sec << ref_tris << " triangles, " << ref.meshes.size() << " meshes, " << poses.size()
        << " test poses: " << mc.held_out << ".\n\n";
    const std::string static_reg = "static+fold0+reg0.1 optimal";
    for (double ratio : ratios) {
      sec << "**" << fmt(100 * ratio, "%.0f") << "%** (target " << size_t(std::llround(ratio * double(ref_tris)))
          << " triangles)\n\n";
      if (mc.multipart)
        sec << "| method | triangles | Hausdorff mean | max | p95 | RMS mean | mean x mo | max x mo | "
               "mean x static+reg | max x static+reg | mesh error max / median (ratio) | bake s |\n"
            << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
      else
        sec << "| method | triangles | Hausdorff mean | max | p95 | RMS mean | mean x mo | max x mo | bake s |\n"
            << "|---|---|---|---|---|---|---|---|---|\n";
      std::map<std::string, Row>& rows = (mc.multipart ? all_multipart : all)[mc.name][ratio];
      for (const MethodCase& method : case_methods) {
        Row row;
        row.method = method.label;
        row.ratio = ratio;
        row.target = size_t(std::llround(ratio * double(ref_tris)));
        std::string tag = method.label;
        std::replace(tag.begin(), tag.end(), ' ', '_');
        std::replace(tag.begin(), tag.end(), '+', 'p');
        row.file = work + "/" + mc.name + "_" + fmt(ratio, "%.2f") + "_" + tag + ".glb";
        const auto t0 = std::chrono::steady_clock::now();
        if (method.meshopt) {
          std::vector<SkinnedMesh> simplified;
          tinygltf::Model out;
          std::vector<std::string> warnings;
          if (!meshopt_simplify_scene(ref, ratio, &simplified, &error) ||
              !export_scene(ref_model, ref, simplified, &out, &error, &warnings) || !save_gltf(out, row.file, &error)) {
            std::fprintf(stderr, "%s meshopt: %s\n", mc.name.c_str(), error.c_str());
            return 1;
          }
        } else {
          BakeOptions bo;
          bo.input = method.uncut && !mc.uncut_path.empty() ? mc.uncut_path : mc.path;
          bo.output = row.file;
          bo.ratio = ratio;
          bo.method = method.method;
          bo.placement = method.placement;
          bo.regularize = method.regularize;
          bo.fold_weight = method.fold;
          bo.poses.bind_weight = method.bind_weight;
          bo.poses.clips = mc.clips;
          bo.poses.source = mc.pose_source;
          bo.pose_config = mc.pose_config;
          bo.per_mesh = method.per_mesh;
          bo.quiet = true;
          const bool spread = mc.multipart && !method.uncut;  // the report's meshes are the pieces
          if (spread) bo.report = row.file.substr(0, row.file.size() - 4) + ".json";
          if (run_bake(bo) != 0) return 1;
          if (spread && !read_spread(bo.report, ref, &row, &error)) {
            std::fprintf(stderr, "%s\n", error.c_str());
            return 1;
          }
        }
        row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        tinygltf::Model cand_model;
        ImportedScene cand;
        if (!load(row.file, &cand_model, &cand, &error) || !metro.measure(cand, &row.m, &error)) {
          std::fprintf(stderr, "%s %s: %s\n", mc.name.c_str(), method.label.c_str(), error.c_str());
          return 1;
        }
        row.triangles = triangles_of(cand);
        rows[method.label] = row;
        std::fprintf(stderr, "  %5.2f %-22s %6zu tris  hausdorff mean %.3f%% max %.3f%%  rms %.4f%%\n", ratio,
                     method.label.c_str(), row.triangles, 100 * row.m.hausdorff_mean / row.m.diagonal,
                     100 * row.m.hausdorff_max / row.m.diagonal, 100 * row.m.rms_mean / row.m.diagonal);
      }
      const Row& mo_row = rows[case_methods.back().label];
      const bool mo_ok = mo_row.m.hausdorff_mean > 1e-6 * mo_row.m.diagonal;  // meshoptimizer changed the model
      const bool reg_ok = rows.count(static_reg) && rows[static_reg].m.hausdorff_mean > 0;
      for (const MethodCase& method : case_methods) {
        const Row& r = rows[method.label];
        const double d = r.m.diagonal;
        sec << "| " << r.method << " | " << r.triangles << (r.triangles > r.target * 102 / 100 + 1 ? " (short)" : "")
            << " | " << pct(r.m.hausdorff_mean / d) << " | " << pct(r.m.hausdorff_max / d) << " | "
            << pct(r.m.hausdorff_p95 / d) << " | " << pct(r.m.rms_mean / d) << " | "
            << (mo_ok ? fmt(r.m.hausdorff_mean / mo_row.m.hausdorff_mean) : std::string("-")) << " | "
            << (mo_ok ? fmt(r.m.hausdorff_max / mo_row.m.hausdorff_max) : std::string("-")) << " | ";
        if (mc.multipart) {
          const Row& g = rows[static_reg];
          sec << (reg_ok ? fmt(r.m.hausdorff_mean / g.m.hausdorff_mean) : std::string("-")) << " | "
              << (reg_ok ? fmt(r.m.hausdorff_max / g.m.hausdorff_max) : std::string("-")) << " | ";
          if (r.has_spread)
            sec << pct(r.mesh_error_max / d) << " / " << pct(r.mesh_error_median / d) << " ("
                << (r.mesh_error_median > 0 ? fmt(r.mesh_error_max / r.mesh_error_median, "%.1f") : std::string("-"))
                << ") | ";
          else
            sec << "- | ";
        }
        sec << fmt(r.seconds) << " |\n";
      }
      sec << "\n";
    }
    if (mc.multipart) {
      // What the locked borders cost: how many vertices they hold, and the targets missed.
      const Row* any = nullptr;
      for (const auto& [label, r] : all_multipart[mc.name][ratios[0]])
        if (r.has_spread) any = &r;
      if (any)
        sec << "Shared borders: " << any->shared_border_vertices << " of " << any->vertices << " vertices ("
            << fmt(100.0 * double(any->shared_border_vertices) / double(std::max<size_t>(any->vertices, 1)), "%.1f")
            << "%) lie on borders between pieces and are locked in every poselod bake.";
      std::string missed;
      for (double ratio : ratios)
        for (const auto& [label, r] : all_multipart[mc.name][ratio])
          if (r.has_spread && r.triangles > r.target * 102 / 100 + 1)
            missed += std::string(missed.empty() ? "" : "; ") + "`" + label + "` at " + fmt(100 * ratio, "%.0f") +
                      "%: " + std::to_string(r.triangles) + " for " + std::to_string(r.target);
      sec << (missed.empty() ? " Every poselod bake reached its target." : " Short of the target: " + missed + ".")
          << "\n\n";
    }
    // Pictures at the middle ratio: the pose method's worst test pose, coloured by error and flat.
    const double pic_ratio = ratios.size() > 1 ? ratios[1] : ratios[0];
    const auto& rows = (mc.multipart ? all_multipart : all)[mc.name][pic_ratio];
    const Row& pose_row = rows.at(case_methods.front().label);
    const std::string worst = pose_row.m.poses[pose_row.m.worst_pose].label;
    PreviewRequest pr;
    pr.files = {mc.path};
    pr.labels = {"original"};
    std::vector<std::string> pictured = split(picture_methods, ',');
    if (mc.multipart) {
      pictured.clear();
      for (const MethodCase& m : case_methods)
        if (!m.meshopt) pictured.push_back(m.label);
    }
    for (const std::string& pm : pictured) {
      if (!rows.count(pm)) continue;
      pr.files.push_back(rows.at(pm).file);
      pr.labels.push_back(pm);
    }
    pr.files.push_back(rows.at(case_methods.back().label).file);
    pr.labels.push_back("meshoptimizer");
    pr.poses = {"bind"};
    pr.extra_poses = {metro.poses()[pose_row.m.worst_pose]};
    pr.width = 240;
    pr.height = mc.name == "FoxClassic" ? 200 : 340;
    pr.azimuth = mc.name == "FoxClassic" ? 70.0f : 25.0f;
    for (const char* color : {"error"}) {
      pr.color = color;
      pr.output = pictures + "/" + mc.name + "_" + color + ".png";
      pr.title = mc.name + " at " + fmt(100 * pic_ratio, "%.0f") + "%, " + color + " colouring";
      if (!run_preview(pr, &error)) std::fprintf(stderr, "preview %s: %s\n", mc.name.c_str(), error.c_str());
    }
    sec << "Worst test pose of `" << case_methods.front().label << "` at " << fmt(100 * pic_ratio, "%.0f") << "%: `"
        << worst << "`.\n\n"
        << "![" << mc.name << " error](results/" << mc.name << "_error.png)\n\n";
    if (mc.multipart)
      multipart_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - case_start).count();
  }

  // Per model: the pose method's and the bake default's ratios to meshoptimizer.
  for (const char* summarized : {"pose optimal", "dsd optimal"}) {
    if (all.empty()) break;
    bool present = false;
    for (const MethodCase& m : methods) present |= m.label == summarized;
    if (!present) continue;
    md << "## Summary: " << summarized << " vs meshoptimizer (Hausdorff mean / max ratio)\n\n| model |";
    for (double r : ratios) md << " " << fmt(100 * r, "%.0f") << "% |";
    md << "\n|---|";
    for (size_t i = 0; i < ratios.size(); ++i) md << "---|";
    md << "\n";
    for (const auto& model : all) {
      md << "| " << model.first << " |";
      for (double r : ratios) {
        const auto& rows = model.second.at(r);
        const Row& p = rows.at(summarized);
        const Row& m = rows.at(methods.back().label);
        if (!(m.m.hausdorff_mean > 1e-6 * m.m.diagonal)) {
          md << " meshoptimizer cannot simplify it (" << m.triangles << " triangles) |";
          continue;
        }
        md << " " << fmt(p.m.hausdorff_mean / m.m.hausdorff_mean) << " / " << fmt(p.m.hausdorff_max / m.m.hausdorff_max)
           << (m.triangles > m.target * 102 / 100 + 1 ? " (meshoptimizer short: " + std::to_string(m.triangles) + ")" : "")
           << " |";
      }
      md << "\n";
    }
    md << "\n";
  }
  // Every method's geometric-mean ratio to meshoptimizer over the models (where meshoptimizer
  // changed the model at all), per target: the basis for the bake's default.
  if (!all.empty()) {
    md << "\n## Summary: every method against meshoptimizer (geometric mean over models of the Hausdorff mean "
          "ratio; in brackets the max ratio)\n\n| method |";
    for (double r : ratios) md << " " << fmt(100 * r, "%.0f") << "% |";
    md << "\n|---|";
    for (size_t i = 0; i < ratios.size(); ++i) md << "---|";
    md << "\n";
    for (const MethodCase& method : methods) {
      if (method.meshopt) continue;
      md << "| " << method.label << " |";
      for (double r : ratios) {
        double log_mean = 0, log_max = 0;
        int n = 0;
        for (const auto& model : all) {
          const auto& rows = model.second.at(r);
          const Row& p = rows.at(method.label);
          const Row& m = rows.at(methods.back().label);
          if (!(m.m.hausdorff_mean > 1e-6 * m.m.diagonal) || !(p.m.hausdorff_mean > 0)) continue;
          log_mean += std::log(p.m.hausdorff_mean / m.m.hausdorff_mean);
          log_max += std::log(p.m.hausdorff_max / m.m.hausdorff_max);
          ++n;
        }
        md << " " << (n ? fmt(std::exp(log_mean / n)) + " (" + fmt(std::exp(log_max / n)) + ")" : std::string("-")) << " |";
      }
      md << "\n";
    }
  }
  // The multi-part section: what the cases are, their tables, and the poselod rows' ratios.
  if (!all_multipart.empty() || !multipart_notes.empty()) {
    md << "\n## Multi-part characters\n\n"
       << "Characters made of many meshes, as bodies exported in parts are: the figure and Xbot's body cut into one "
          "mesh per dominant joint (`split_mesh_by_joint`, tools/procedural/piece_split.h), neighbouring pieces "
          "meeting along open borders whose vertices coincide. Each is measured on the same held-out motion and test "
          "poses as its uncut version above, against the cut character. Where two pieces meet the bake locks the border in both "
          "(tools/bake/shared_borders.h), so the pieces stay joined at every level; those vertices never collapse, so "
          "the pieces' simplest levels hold more triangles than a whole mesh's would and a low target may not be "
          "reached. meshoptimizer simplifies each piece on its own and does not keep their borders joined.\n\n"
       << "Methods: `dsd optimal` is the bake's default, one error budget for the whole file (the triangles go where "
          "the pose-aware error is lowest over all meshes); `dsd optimal per-mesh` is `--per-mesh` (each mesh to the "
          "ratio on its own); `static+fold0+reg0.1 optimal` (`static+reg`) is the regularized bind-pose baseline, "
          "also under the character's budget; `dsd optimal uncut` is the bake's default on the character before the "
          "cut (no borders to lock), measured against the same pieces: what the cut costs; `meshoptimizer` as above. "
          "`x static+reg` is the ratio to `static+reg` at "
          "the same target. `mesh error max / median` is, over the meshes, the largest and the median of each mesh's "
          "own error at its level as the bake reports it (`error` under the character's budget, `max_error` times the "
          "mesh's error scale with `--per-mesh`; the bake's estimate, not the measured distance), as a percentage of "
          "the diagonal, and in brackets their ratio: near 1 when the meshes share one error, large when some meshes "
          "were simplified much further than others.\n\n"
       << multipart_notes << mp.str();
    const std::string static_reg = "static+fold0+reg0.1 optimal";
    const std::string mo_label = multipart_methods.back().label;
    md << "#### Summary: poselod against meshoptimizer and static+reg (Hausdorff mean / max ratio)\n\n"
       << "| model | method |";
    for (double r : ratios)
      md << " " << fmt(100 * r, "%.0f") << "% x mo | " << fmt(100 * r, "%.0f") << "% x static+reg |";
    md << "\n|---|---|";
    for (size_t i = 0; i < ratios.size(); ++i) md << "---|---|";
    md << "\n";
    for (const auto& model : all_multipart)
      for (const MethodCase& method : multipart_methods) {
        if (method.meshopt || method.uncut || method.label == static_reg) continue;
        md << "| " << model.first << " | " << method.label << " |";
        for (double r : ratios) {
          const auto& rows = model.second.at(r);
          const Row& p = rows.at(method.label);
          for (const std::string& base : {mo_label, static_reg}) {
            if (!rows.count(base) || !(rows.at(base).m.hausdorff_mean > 1e-6 * p.m.diagonal)) {
              md << " - |";
              continue;
            }
            const Row& b = rows.at(base);
            md << " " << fmt(p.m.hausdorff_mean / b.m.hausdorff_mean) << " / "
               << fmt(p.m.hausdorff_max / b.m.hausdorff_max) << " |";
          }
        }
        md << "\n";
      }
    md << "\nThe multi-part cases took " << fmt(multipart_seconds / 60.0, "%.1f") << " minutes of this run.\n";
  }
  const double minutes = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count() / 60.0;
  md << "\nRun: `" << argv[0];
  for (int i = 1; i < argc; ++i) md << " " << argv[i];
  md << "` from the repository root (Release build), " << fmt(minutes, "%.1f") << " minutes on this machine.\n";
  // The performance section (bench_scale, bench_playback) follows a marker line; keep it.
  std::string kept;
  {
    std::ifstream old(out_md);
    const std::string text((std::istreambuf_iterator<char>(old)), std::istreambuf_iterator<char>());
    const size_t at = text.find(kPerformanceMarker);
    if (at != std::string::npos) kept = "\n" + text.substr(at);
  }
  std::ofstream(out_md) << md.str() << kept;
  std::fprintf(stderr, "wrote %s (%.1f min)\n", out_md.c_str(), minutes);
  return 0;
}
